"""g2o reading, writing and round trips."""

from __future__ import annotations

import numpy as np
import pytest

from ackernav.slam.g2o import G2oError, format_g2o, parse_g2o, read_g2o, write_g2o

TEXT = """# a tiny graph
VERTEX_SE2 10 0 0 0
VERTEX_SE2 11 1.0 0.1 0.2
VERTEX_SE2 12 2.0 0.3 0.5
EDGE_SE2 10 11 1.0 0.0 0.2 100 0 0 100 0 1000
EDGE_SE2 11 12 1.0 0.1 0.3 50 1 2 60 3 500
EDGE_SE2 10 12 2.1 0.2 0.5 10 0 0 10 0 100
FIX 10
VERTEX_XY 99 1 2
"""


def test_parse_reindexes_and_fills_symmetric_information() -> None:
    f = parse_g2o(TEXT)
    g = f.graph
    assert f.vertex_ids == (10, 11, 12)
    assert g.num_vertices == 3 and g.num_edges == 3
    assert g.fixed == (0,)
    assert f.skipped == {"VERTEX_XY": 1}
    np.testing.assert_array_equal(g.information[1], [[50, 1, 2], [1, 60, 3], [2, 3, 500]])
    np.testing.assert_array_equal(g.edge_j, [1, 2, 2])


def test_round_trip_is_exact(tmp_path) -> None:
    f = parse_g2o(TEXT)
    f.graph.poses[1, 0] = 1.0 / 3.0
    path = tmp_path / "g.g2o"
    write_g2o(path, f.graph, f.vertex_ids)
    back = read_g2o(path)
    np.testing.assert_array_equal(back.graph.poses, f.graph.poses)
    np.testing.assert_array_equal(back.graph.information, f.graph.information)
    np.testing.assert_array_equal(back.graph.measurements, f.graph.measurements)
    assert back.vertex_ids == f.vertex_ids
    assert format_g2o(back.graph, back.vertex_ids) == format_g2o(f.graph, f.vertex_ids)


@pytest.mark.parametrize(("text", "needle"), [
    ("", "no VERTEX_SE2"),
    ("VERTEX_SE2 0 0 0\n", ":1: expected 4 values"),
    ("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "undefined vertex"),
    ("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 a 0 0\n", ":2: not a number"),
    ("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 0 0 0\n", "defined twice"),
])
def test_malformed_input_names_the_line(text: str, needle: str) -> None:
    with pytest.raises(G2oError, match=needle):
        parse_g2o(text, "x.g2o")


@pytest.mark.parametrize(("edge", "needle"), [
    ("EDGE_SE2 11 12 1 0 0 0 0 0 0 0 0", r"g\.g2o:5: EDGE_SE2 11 -> 12: information matrix "
     r"is all zero"),
    ("EDGE_SE2 11 12 1 0 0 -5 0 0 10 0 10", r"g\.g2o:5: .*not positive definite"),
    ("EDGE_SE2 11 12 1 0 0 1 2 0 1 0 1", r"g\.g2o:5: .*not positive definite"),
])
def test_bad_information_matrix_names_the_edge_line(tmp_path, edge: str, needle: str) -> None:
    text = ("VERTEX_SE2 10 0 0 0\nVERTEX_SE2 11 1 0 0\nVERTEX_SE2 12 2 0 0\n"
            "EDGE_SE2 10 11 1 0 0 1 0 0 1 0 1\n" + edge + "\n")
    path = tmp_path / "g.g2o"
    path.write_text(text)
    with pytest.raises(G2oError, match=needle):
        read_g2o(path)


def test_disconnected_graph_names_the_loose_vertex(tmp_path) -> None:
    text = ("VERTEX_SE2 10 0 0 0\nVERTEX_SE2 11 1 0 0\nVERTEX_SE2 12 2 0 0\n"
            "VERTEX_SE2 13 3 0 0\nEDGE_SE2 10 11 1 0 0 1 0 0 1 0 1\n"
            "EDGE_SE2 12 13 1 0 0 1 0 0 1 0 1\n")
    path = tmp_path / "g.g2o"
    path.write_text(text)
    with pytest.raises(G2oError, match=r"g\.g2o:3: VERTEX_SE2 12 is not connected by edges to "
                       r"vertex 10 \(the graph has 2 disconnected parts, 2 vertices apart\)"):
        read_g2o(path)
