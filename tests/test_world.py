"""utilitor.World: world files, ROS maps read as Nav2 reads them, raycasts against hand geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
import utilitor
from conftest import REPO
from PIL import Image

HAND = """\
world:
  walls:    [{from: [5, -5], to: [5, 5], thickness: 0.0}]
  boxes:    [{center: [0, 3], size: [2.0, 1.0], yaw: 0.0}]
  circles:  [{center: [-3, 0], radius: 0.5}]
  polygons: [{points: [[0, -2], [1, -3], [-1, -3]]}]
  moving:   [{circle: {radius: 0.25}, path: [[2, -4], [2, 4]], speed: 1.0, mode: bounce}]
"""


@pytest.fixture
def hand(tmp_path):
    (tmp_path / "w.yaml").write_text(HAND)
    return utilitor.World.load(tmp_path / "w.yaml")


def test_raycasts_against_hand_geometry(hand):
    # along +x at y = 0.5 (above the moving post's path at t = 0): the wall at x = 5
    assert hand.raycast(0, 0.5, 0, 10) == pytest.approx(5.0)
    # the box's lower face y = 2.5, from the origin straight up
    assert hand.raycast(0, 0, math.pi / 2, 10) == pytest.approx(2.5)
    # the circle: 3 − 0.5 to the left
    assert hand.raycast(0, 0, math.pi, 10) == pytest.approx(2.5)
    # the polygon's apex (0, −2) straight down
    assert hand.raycast(0, 0, -math.pi / 2, 10) == pytest.approx(2.0)
    # a box corner at 45°: from (2, 1.5) toward (1, 2.5), the corner of the box
    assert hand.raycast(2, 1.5, 3 * math.pi / 4, 10) == pytest.approx(math.sqrt(2))
    # grazing the circle's top: the ray y = 0.5 from x = −10 touches (−3, 0.5)
    assert hand.raycast(-10, 0.5, 0, 20) == pytest.approx(7.0, abs=1e-6)
    # nothing within range, and a ray that starts inside an obstacle
    assert hand.raycast(0, 0.5, 0, 4.0) == math.inf
    assert hand.raycast(-3, 0, 1.0, 10) == 0.0


def test_moving_obstacles_are_where_they_are_at_t(hand):
    # The post starts at (2, −4) and moves up at 1 m/s: at t = 4 it is at (2, 0).
    assert hand.raycast(0, 0, 0, 10, t=0) == pytest.approx(5.0)
    assert hand.raycast(0, 0, 0, 10, t=4) == pytest.approx(1.75)
    assert not hand.is_free(2, 0, t=4) and hand.is_free(2, 0, t=0)


def test_raycast_many_matches_raycast(hand):
    rng = np.random.default_rng(3)
    xs, ys, yaws = rng.uniform(-4, 4, 500), rng.uniform(-4, 4, 500), rng.uniform(-math.pi, math.pi, 500)
    many = hand.raycast_many(xs, ys, yaws, 8.0, t=1.5)
    assert many.shape == (500,)
    one = [hand.raycast(x, y, a, 8.0, t=1.5) for x, y, a in zip(xs, ys, yaws, strict=True)]
    np.testing.assert_array_equal(many, one)


def test_is_free_with_a_radius(hand):
    assert hand.is_free(-3, 1.1, radius=0.55)
    assert not hand.is_free(-3, 1.1, radius=0.65)


def nav2_classes(pgm, yaml):
    """Occupancy the way Nav2's map_server defines it, computed here with PIL from the image."""
    shade = np.asarray(Image.open(pgm), dtype=float) / 255.0
    p = 1.0 - shade if yaml.get("negate", 0) == 0 else shade
    return np.where(p > yaml["occupied_thresh"], 100, np.where(p < yaml["free_thresh"], 0, -1))


def test_the_turtlebot3_map_matches_nav2_cell_by_cell():
    src = REPO / "crates" / "utilitor-core" / "data" / "maps" / "turtlebot3_world"  # the TurtleBot3 project's files
    meta = {"occupied_thresh": 0.65, "free_thresh": 0.196, "negate": 0}
    classes = nav2_classes(src / "map.pgm", meta)
    h, w = classes.shape
    assert (h, w) == (384, 384)
    world = utilitor.World.load(src / "map.yaml")
    builtin = utilitor.World.load("builtin:turtlebot3_world")
    # Cell centres in the world: origin (−10, −10), 0.05 m cells, image row 0 at the top.
    rows, cols = np.mgrid[0:h, 0:w]
    xs = -10.0 + (cols + 0.5) * 0.05
    ys = -10.0 + (h - 1 - rows + 0.5) * 0.05
    free = np.array([world.is_free(x, y) for x, y in zip(xs.ravel(), ys.ravel(), strict=True)]).reshape(h, w)
    np.testing.assert_array_equal(free, classes == 0)  # unknown blocks by default
    data = builtin.drawing()["maps"][0]["data"]
    np.testing.assert_array_equal(data[::-1], classes)
    assert (classes == 100).sum() > 100 and (classes == 0).sum() > 1000  # a real map, not a blank


def test_a_rotated_negated_map_puts_its_cell_where_the_hand_says(tmp_path):
    # 4 × 3 image, one white pixel (occupied, as negate is 1) at image row 0, column 3.
    img = np.zeros((3, 4), dtype=np.uint8)
    img[0, 3] = 255
    Image.fromarray(img).save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text(
        "image: m.png\nresolution: 0.5\norigin: [1.0, 2.0, 1.5707963267948966]\nnegate: 1\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    world = utilitor.World.load(tmp_path / "m.yaml")
    # Map frame: the cell is column 3, row 2 (the top row): x ∈ [1.5, 2], y ∈ [1, 1.5].
    # Turned by 90° about (1, 2): world x = 1 − y_map, y = 2 + x_map → x ∈ [−0.5, 0], y ∈ [3.5, 4].
    assert not world.is_free(-0.25, 3.75)
    assert world.is_free(-0.25, 3.25) and world.is_free(0.25, 3.75)
    assert world.raycast(-0.25, 0.0, math.pi / 2, 10) == pytest.approx(3.5)


@pytest.mark.parametrize(
    ("yaml", "image", "message"),
    [
        ("image: gone.pgm\n", None, "m.yaml:1:8: image: "),
        ("image: m.pgm\n", b"P5\n4 4\n255\n\x00", "truncated: 4 × 4 = 16 pixels expected, 1 found"),
        ("image: m.pgm\n", b"JUNK", "not a PGM (P5/P2) or PNG image"),
        ("image: m.pgm\noccupied_thresh: 1.5\n", b"P2 1 1 255 0", "occupied_thresh: must be in [0, 1], got 1.5"),
        ("image: m.pgm\nfree_thresh: 0.9\n", b"P2 1 1 255 0", "free_thresh: must be below occupied_thresh"),
        ("image: m.pgm\nresolution: -1\n", b"P2 1 1 255 0", "resolution: must be > 0, got -1"),
        ("image: m.pgm\nresolutoin: 1\n", b"P2 1 1 255 0", "unknown key 'resolutoin' (did you mean 'resolution'?)"),
    ],
)
def test_bad_maps_are_named_errors(tmp_path, yaml, image, message):
    base = {
        "image": "m.pgm",
        "resolution": "0.05",
        "origin": "[0, 0, 0]",
        "negate": "0",
        "occupied_thresh": "0.65",
        "free_thresh": "0.196",
    }
    given = dict(line.split(": ", 1) for line in yaml.strip().splitlines())
    if "resolutoin" in given:
        base.pop("resolution")
    base.update(given)
    (tmp_path / "m.yaml").write_text("".join(f"{k}: {v}\n" for k, v in base.items()))
    if image is not None:
        (tmp_path / "m.pgm").write_bytes(image)
    with pytest.raises(utilitor.LoadError) as info:
        utilitor.World.load(tmp_path / "m.yaml")
    assert message in str(info.value)
    assert str(tmp_path / "m.yaml") in str(info.value)


def test_bad_world_files_name_the_key(tmp_path):
    cases = {
        "world:\n  circles: [{center: [0, 0], radius: -1}]\n": "w.yaml:2:38: world.circles[0].radius: must be > 0",
        "world:\n  boxs: []\n": "unknown key 'boxs' (did you mean 'boxes'?)",
        "world:\n  maps: [{file: nowhere.yaml}]\n": "world.maps[0].file: no such map file",
        "world:\n  moving: [{path: [[0, 0]], speed: 1}]\n": "give exactly one shape of `circle`, `box` or `polygon`",
        "world:\n  polygons: [{points: [[0, 0], [1, 1]]}]\n": "a polygon needs at least 3 points, got 2",
        "world:\n  bounds: [5, 5, -5, -5]\n": "world.bounds: must be [xmin, ymin, xmax, ymax] with min < max",
    }
    for text, message in cases.items():
        (tmp_path / "w.yaml").write_text(text)
        with pytest.raises(utilitor.LoadError) as info:
            utilitor.World.load(tmp_path / "w.yaml")
        assert message in str(info.value), text
    with pytest.raises(utilitor.LoadError, match=r"no such built-in map .*did you mean 'builtin:turtlebot3_world'"):
        utilitor.World.load("builtin:turtlebot3")
