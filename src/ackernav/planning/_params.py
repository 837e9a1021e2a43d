"""Layout of the Hybrid-A* kernels' parameter and state vectors (indices)."""

from __future__ import annotations

# Layout of the float parameter vector ``pf``.
PF_R, PF_TRAVEL, PF_REWARD, PF_COSTPEN, PF_NONSTRAIGHT, PF_CHANGE, PF_REVERSE = range(7)
PF_RATIO, PF_MAXLEN, PF_MAXCOST, PF_TOL, PF_OFF, PF_RAD, PF_GX, PF_GY, PF_GT = range(7, 16)
PF_HWEIGHT = 17  # multiplies the heuristic (1: Nav2's)
PF_DELTA = 16  # heading of bin k: k * 2 pi / bins + delta (the start's heading is a bin)
PF_WTURN, PF_WREV, PF_HSCALE = 18, 19, 20  # far-field RS weights, scale of the RS heuristic
PF_ASTEP = 21  # sample step (radii) along an analytic expansion: the swept-check spacing
PF_HL, PF_HW = 22, 23  # half length / width (cells) of the grown footprint, exact checks
PF_CUSP = 24  # cost (cells) of a switch between forward and reverse
PF_SX, PF_SY, PF_NEAR2 = 25, 26, 27  # search root; squared reach (cells) of the exact checks
N_PF = 28
# Layout of the integer parameter vector ``pi``.
PI_BINS, PI_SUB, PI_BSHIFT, PI_UNKNOWN, PI_RS, PI_GOALKEY, PI_MAXIT, PI_OVERRIDE = range(8)
PI_THRESH, PI_HALF, PI_BINS_ANY, PI_FAR = 8, 9, 10, 11
PI_CELL = 12  # node (closed-set) cells are PI_CELL x PI_CELL costmap cells
PI_NSUB = 13  # intermediate poses per primitive checked between its ends (swept check)
PI_FLIP = 14  # 1: the search runs from the goal, so its forward motions are driven reversing
N_PI = 15
# Layout of the int64 state vector ``meta``.
M_NODES, M_HEAP, M_ITER, M_GEN, M_COUNTDOWN, M_RESULT, M_TOLNODE, M_WORD, M_HEAP2 = range(9)
# Layout of the float state vector ``fmeta``: closest h, best tolerance distance, 5 lengths.
F_CLOSEST, F_TOLDIST, F_LEN = 0, 1, 2
