"""The evaluator: the only code that reads the simulator's truth (``SimInfo``, the ``World``)
during a run. It watches the run as a step observer, then judges the outcome on the TRUE
pose and the exact geometry; the mission's own status is one of its inputs, reported beside
it (as Gymnasium keeps the truth in ``info``)."""
