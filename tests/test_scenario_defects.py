"""The last scenario defects (reliability issue, third pass): a denormal or otherwise
too-short duration, a negative placement seed, ``base_region`` without ``placement`` are
one-line errors; a region of one pose is run once; an alias bomb is refused before it is
expanded (its count re-derived here from the closed form of the nesting)."""

import pytest
from small_case import small_carm_yaml
from test_placement import GANTRY_URDF, GANTRY_YAML

import drakerelax as dr
from drakerelax.errors import DrakeRelaxError
from drakerelax.limits import MAX_YAML_NODES
from drakerelax.scenario.yaml_checks import expanded_size, parse_spec


@pytest.mark.parametrize("duration", ["5.0e-324", "1.0e-300", "1.0e-103", "1.0e-7"])
def test_a_duration_too_short_for_the_law_is_one_line(duration):
    text = small_carm_yaml().replace("duration: 4.0", f"duration: {duration}")
    with pytest.raises(DrakeRelaxError, match=r"motion_law.trapezoidal.duration: .* too short"):
        dr.scenario_from_yaml(text)


def test_a_denormal_duration_of_a_case_b_file_is_one_line():
    from drakerelax.scenario import scenario_path

    text = scenario_path("carm_case_b").read_text()
    text = text.replace("duration: 10.0", "duration: 5.0e-324")
    assert "5.0e-324" in text
    with pytest.raises(DrakeRelaxError) as error:
        dr.scenario_from_yaml(text, scenario_path("carm_case_b").parent)
    assert "too short" in str(error.value) and "\n" not in str(error.value)


@pytest.fixture
def gantry(tmp_path):
    (tmp_path / "gantry.urdf").write_text(GANTRY_URDF)
    return tmp_path


@pytest.mark.parametrize("seed", ["-1", "4294967296", "-9007199254740992"])
def test_a_placement_seed_out_of_range_is_one_line(gantry, seed):
    text = GANTRY_YAML.replace("seed: 0", f"seed: {seed}")
    with pytest.raises(DrakeRelaxError, match=r"^placement.seed: must be an integer in"):
        dr.scenario_from_yaml(text, gantry)
    with pytest.raises(DrakeRelaxError, match=r"^placement.seed"):
        dr.place(dr.scenario_from_yaml(GANTRY_YAML, gantry), seed=int(seed))


def test_base_region_without_placement_is_an_error(gantry):
    text = GANTRY_YAML.split("placement:")[0]
    with pytest.raises(DrakeRelaxError, match=r"^robot.base_region: given without placement"):
        dr.scenario_from_yaml(text, gantry)


def test_a_region_of_one_pose_runs_once(gantry):
    text = GANTRY_YAML.replace("yaw_deg: [20, 40]", "yaw_deg: [30, 30]")
    found = dr.place(dr.scenario_from_yaml(text, gantry))
    screened = [p for p in found.placements if p.stage in ("sample", "reference")]
    assert len(screened) == 1  # was samples + 1 = 4 runs of the same pose
    assert any("single pose" in note for note in found.notes)


def _bomb(levels, fan=10):
    lines = ["  a0: &a0 [" + ",".join(["1"] * fan) + "]"]
    for i in range(1, levels):
        lines.append(f"  a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * fan) + "]")
    return "name: x\n_bomb:\n" + "\n".join(lines) + "\n"


def _closed_form(levels, fan=10):
    """Nodes of the bomb expanded: the root map, its key 'name' and value, the key
    '_bomb' and its map, then per level i a key and a list of size s_i, s_0 = 1 + fan,
    s_i = 1 + fan * s_(i-1)."""
    size, total = 1 + fan, 0
    for _ in range(levels):
        total += 1 + size
        size = 1 + fan * size
    return 1 + 2 + 2 + total


def test_alias_counts_are_exact_and_a_bomb_is_refused_before_expanding():
    import yaml

    for levels in (1, 2, 3, 4):
        node = yaml.compose(_bomb(levels))
        assert expanded_size(node) == _closed_form(levels)
    assert _closed_form(40) > MAX_YAML_NODES
    with pytest.raises(DrakeRelaxError, match=r"more than 1,000,000 YAML nodes"):
        parse_spec(_bomb(40))  # 10⁴⁰ nodes expanded: refused on ~ 40 × 10 composed nodes


def test_an_alias_inside_its_own_anchor_is_refused():
    with pytest.raises(DrakeRelaxError, match="alias inside its own anchor"):
        parse_spec("name: x\n_a: &a [1, *a]\n")
