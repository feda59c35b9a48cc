"""The .con.xml edit: one connection's shape set (added if missing), comments and the other
elements kept, the edge's other connections written beside it, idempotent."""

from __future__ import annotations

import numpy as np
import pytest

from sim.errors import ConfigError
from sim.scenario.con_xml import set_connection_shape

SOURCE = """<?xml version="1.0" encoding="UTF-8"?>
<!-- my notes on this junction -->
<connections>
    <connection from="A" to="B" fromLane="0" toLane="0" shape="0,0 1,1"/>
    <connection from="C" to="D" fromLane="1" toLane="0"/>
</connections>
"""
POINTS = np.array([[0.0, 0.0], [0.5, 0.0004], [1.0, 0.0016]])


def test_the_shape_is_replaced_and_the_rest_kept(tmp_path):
    path = tmp_path / "g.con.xml"
    path.write_text(SOURCE)
    assert set_connection_shape(path, "A", 0, "B", 0, POINTS, keep=(("A", 0, "E", 0),))
    text = path.read_text()
    assert "my notes on this junction" in text
    assert 'shape="0.000,0.000 0.500,0.000 1.000,0.002"' in text and "0,0 1,1" not in text
    assert 'from="C" to="D" fromLane="1" toLane="0"' in text
    assert 'from="A" to="E" fromLane="0" toLane="0"' in text
    assert not set_connection_shape(path, "A", 0, "B", 0, POINTS, keep=(("A", 0, "E", 0),))
    assert path.read_text() == text


def test_a_missing_file_is_created(tmp_path):
    path = tmp_path / "new.con.xml"
    assert set_connection_shape(path, "A", 1, "B", 2, POINTS)
    assert 'from="A" to="B" fromLane="1" toLane="2" shape=' in path.read_text()


@pytest.mark.parametrize("text,match", [
    ("<connections><connection", "not well-formed XML"),
    ("<edges/>", "expected <connections>"),
    ('<connections><connection from="A" to="B" fromLane="0" toLane="0"/>'
     '<connection from="A" to="B" fromLane="0" toLane="0"/></connections>', "keep one"),
])
def test_a_bad_file_is_refused_and_left_alone(tmp_path, text, match):
    path = tmp_path / "g.con.xml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        set_connection_shape(path, "A", 0, "B", 0, POINTS)
    assert path.read_text() == text
