"""The committed diagrams/ are what `lwa4-sim diagram` generates from the code."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lwa4_drake.results.system_diagrams import (
    diagram_sources,
    normalized_dot,
    write_diagrams,
)

COMMITTED = Path(__file__).resolve().parents[1] / "diagrams"
#: The arm's plant is "NAME_plant" (lwa4_plant, kinova_gen3_plant).
PAPER_BLOCKS = ("task_space_controller (11)", "_objective (17)", "zero_order_hold",
                "_plant", "scene_graph")
#: The compiled runtime's diagrams: the objective, the law and the filter in one block.
COMPILED_BLOCKS = ("compiled_controller (11), (17), CBF", "zero_order_hold", "_plant",
                   "scene_graph")


def drawn_blocks(name: str) -> tuple[str, ...]:
    return COMPILED_BLOCKS if "runtime=compiled" in " ".join(diagram_sources()[name][1]) \
        else PAPER_BLOCKS
#: The trajectory block: the paper's trapezoid, or the path whose speed the filter scales.
TRAJECTORY_BLOCKS = ("trapezoidal_trajectory", "scaled_path")


def test_normalized_dot_renumbers_ids_by_appearance():
    assert normalized_dot("digraph _85 {\ns7 -> s3\ns2 -> s7\ncluster85x; s7; }") == \
        "digraph _0 {\ns1 -> s2\ns3 -> s1\ncluster0x; s1; }"


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    out = tmp_path_factory.mktemp("diagrams")
    write_diagrams(out)
    return out


def test_committed_dot_files_match_the_code(generated):
    for name in diagram_sources():
        fresh = (generated / f"{name}.dot").read_text()
        committed = COMMITTED / f"{name}.dot"
        assert committed.is_file(), f"run `lwa4-sim diagram`: {committed} is missing"
        assert committed.read_text() == fresh, f"run `lwa4-sim diagram`: {name}.dot is stale"
        for block in drawn_blocks(name):
            assert block in fresh
        assert any(block in fresh for block in TRAJECTORY_BLOCKS)


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
def test_committed_svgs_match_and_name_the_paper_blocks(generated):
    for name in diagram_sources():
        fresh = (generated / f"{name}.svg").read_text()
        assert (COMMITTED / f"{name}.svg").read_text() == fresh, f"{name}.svg is stale"
        for block in drawn_blocks(name):
            assert block in fresh
        assert any(block in fresh for block in TRAJECTORY_BLOCKS)


def test_the_safety_filter_sits_between_the_controller_and_the_hold():
    from lwa4_drake.simulation.diagram import build_diagram
    from lwa4_drake.simulation.scenario import load_scenario

    diagram, h = build_diagram(load_scenario("benchmark", ["safety.enabled=true",
                                                           "control.runtime=blocks"]))
    feeds = {(sink.get_name(), int(port)): (source.get_name(), int(out))
             for (sink, port), (source, out) in diagram.connection_map().items()}
    assert feeds[("zero_order_hold", 0)][0] == "safety_filter (CBF)"
    filter_inputs = {h.safety.get_input_port(i).get_name(): feeds[("safety_filter (CBF)", i)]
                     for i in range(h.safety.num_input_ports())}
    controller = h.controller.get_name()
    assert filter_inputs["nominal_torque"] == (controller, 0)
    assert filter_inputs["nominal_acceleration"][0] == controller
    assert filter_inputs["clearance"][0] == h.objective.get_name()
