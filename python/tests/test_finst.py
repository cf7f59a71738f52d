# Tests of the Python module against independent truth: a hand-made scene
# with known objects, the same cloud in every accepted shape and type, and
# `finst run` / `finst eval` on the same frames (the command-line tool is the
# reference: FINST_CLI names it).
import json
import os
import shutil
import subprocess
import tempfile
import sys
import threading

import numpy as np
import pytest

import finst


def table_with_boxes(boxes, spacing=0.004):
    """An organized-looking scene seen from the origin along +z: a table
    plane at z = 1 m and, standing on it towards the camera, boxes given as
    (x0, x1, y0, y1, height); the camera sees their top faces. Returns the
    N x 3 points and the truth per point (0 table, k the k-th box)."""
    points, truth = [], []
    xs = np.arange(-0.4, 0.4, spacing)
    for x in xs:
        for y in xs:
            inside = [k for k, (x0, x1, y0, y1, _) in enumerate(boxes) if x0 - 0.02 <= x <= x1 + 0.02 and y0 - 0.02 <= y <= y1 + 0.02]
            if not inside:  # the table, kept 2 cm away from the boxes' sides
                points.append((x, y, 1.0))
                truth.append(0)
    for k, (x0, x1, y0, y1, h) in enumerate(boxes):
        for x in np.arange(x0, x1, spacing):
            for y in np.arange(y0, y1, spacing):
                points.append((x, y, 1.0 - h))
                truth.append(k + 1)
    return np.array(points, np.float32), np.array(truth)


def test_two_boxes_on_a_table_are_two_objects_and_the_table_background():
    boxes = [(-0.20, -0.10, -0.05, 0.05, 0.06), (0.08, 0.16, -0.10, 0.0, 0.05)]
    xyz, truth = table_with_boxes(boxes)
    ind = finst.Individuator("location")
    labels, objects = ind.process(xyz)
    assert labels.shape == (len(xyz),) and labels.dtype == np.uint32
    assert np.all(labels[truth == 0] == 0)
    ids = set()
    for k in (1, 2):
        got = np.unique(labels[truth == k])
        assert len(got) == 1 and got[0] != 0, f"box {k} is one object"
        ids.add(int(got[0]))
    assert len(ids) == 2
    assert sorted(o["id"] for o in objects) == sorted(ids)
    for o in objects:
        k = [b for b in (1, 2) if labels[truth == b][0] == o["id"]][0]
        members = np.flatnonzero(truth == k)
        assert np.array_equal(np.sort(o["points"]), members)
        x0, x1, y0, y1, h = boxes[k - 1]
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2, 1.0 - h])
        assert np.allclose(o["centroid"], centre, atol=0.006)
        assert o["covariance"].shape == (3, 3) and np.allclose(o["covariance"], o["covariance"].T)
        assert o["state"] == "new"
    # The next frame: the same objects keep their IDs.
    again, objects = ind.process(xyz)
    assert np.array_equal(again, labels)
    assert all(o["state"] == "tracked" for o in objects)


def test_every_shape_and_type_of_one_cloud_gives_the_same_labels():
    xyz, _ = table_with_boxes([(-0.1, 0.0, -0.05, 0.05, 0.05)])
    n = len(xyz) - len(xyz) % 10
    xyz = xyz[:n]
    flat, _ = finst.Individuator("location").process(xyz)
    grid, _ = finst.Individuator("location").process(xyz.reshape(10, n // 10, 3))
    wide, _ = finst.Individuator("location").process(xyz.astype(np.float64))
    assert grid.shape == (10, n // 10)
    assert np.array_equal(grid.reshape(-1), flat)
    assert np.array_equal(wide, flat)
    assert flat.max() > 0


def test_points_without_depth_are_background_and_an_empty_frame_is_empty():
    xyz, truth = table_with_boxes([(-0.1, 0.0, -0.05, 0.05, 0.05)])
    xyz[::7] = np.nan
    labels, _ = finst.Individuator("location").process(xyz)
    assert np.all(labels[::7] == 0)
    assert labels[truth == 1].max() > 0
    empty, objects = finst.Individuator().process(np.zeros((0, 3), np.float32))
    assert empty.shape == (0,) and objects == []
    nan, objects = finst.Individuator().process(np.full((48, 64, 3), np.nan))
    assert nan.shape == (48, 64) and not nan.any() and objects == []


def test_bad_input_is_a_python_exception_with_finsts_message():
    ind = finst.Individuator()
    with pytest.raises(ValueError, match="N×3 or H×W×3"):
        ind.process(np.zeros((10, 2)))
    with pytest.raises(ValueError, match="shape of xyz"):
        ind.process(np.zeros((10, 3)), rgb=np.zeros((9, 3), np.uint8))
    with pytest.raises(ValueError, match="unknown method"):
        finst.Individuator("best")
    with pytest.raises(finst.Error, match="leaf must be > 0"):
        finst.Individuator(config={"front_end": {"leaf": -1.0}})
    with pytest.raises(finst.Error, match="is not a parameter"):
        finst.Individuator(config={"front_end": {"lief": 0.01}})
    with pytest.raises(TypeError):
        finst.Individuator(config=3)
    with tempfile.TemporaryDirectory() as d:
        bad = os.path.join(d, "cut.pcd")
        with open(bad, "w") as f:
            f.write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                    "WIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary\n\x00\x00")
        with pytest.raises(finst.Error, match="cut.pcd"):
            finst.read_pcd(bad)
        with pytest.raises(finst.Error):
            finst.read_pcd(os.path.join(d, "none.pcd"))


def test_a_config_file_and_a_dict_are_the_same_config():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "c.json")
        config = {"method": "location", "front_end": {"segmentation": "euclidean"}}
        with open(path, "w") as f:
            json.dump(config, f)
        xyz, _ = table_with_boxes([(-0.1, 0.0, -0.05, 0.05, 0.05), (0.02, 0.1, -0.05, 0.05, 0.04)])
        a, _ = finst.Individuator(config=path).process(xyz)
        b, _ = finst.Individuator(config=config).process(xyz)
        assert finst.Individuator(config=path).method == "location"
        assert np.array_equal(a, b)


def test_instances_in_threads_give_the_results_of_one_after_another():
    xyz, _ = table_with_boxes([(-0.1, 0.0, -0.05, 0.05, 0.05), (0.05, 0.12, -0.05, 0.05, 0.06)])
    want, _ = finst.Individuator().process(xyz)
    got = [None] * 4

    def work(k):
        got[k] = finst.Individuator().process(xyz)[0]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(g, want) for g in got)


@pytest.fixture(scope="module")
def sequence():
    cli = os.environ.get("FINST_CLI")
    if not cli:
        pytest.skip("FINST_CLI (the finst tool) is not set")
    base = os.environ.get("FINST_TEST_TMP") or tempfile.gettempdir()
    os.makedirs(base, exist_ok=True)
    root = tempfile.mkdtemp(dir=base)
    truth, result = os.path.join(root, "truth"), os.path.join(root, "result")
    subprocess.run([cli, "sim", "--scenario", "unstacking", "--seed", "71", "--frames", "30", "--output", truth],
                   check=True, capture_output=True)
    subprocess.run([cli, "run", "--input", truth, "--output", result], check=True, capture_output=True)
    yield cli, truth, result
    shutil.rmtree(root)


def frames_of(folder):
    return sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".pcd"))


def test_labels_equal_finst_runs_on_the_same_frames(sequence):
    _, truth, result = sequence
    inputs, outputs = frames_of(truth), frames_of(result)
    assert len(inputs) == len(outputs) == 30
    # finst run takes the workspace from the sequence's sequence.json, as
    # Individuator(sequence=...) does. An instance without it finds the centre
    # from the first frame (here 0.1 mm nearer the camera): the crop keeps a
    # point or two more at the sphere's surface, the table plane fitted to the
    # voxels moves in its sixth decimal, and a few points of the table band
    # change label.
    same, alone = finst.Individuator(sequence=truth), finst.Individuator()
    differing = 0
    for i, o in zip(inputs, outputs):
        frame = finst.read_pcd(i)
        assert frame["xyz"].shape == (frame["height"], frame["width"], 3)
        labels, _ = same.process(frame["xyz"], frame["rgb"])
        theirs = finst.read_pcd(o)["label"]
        assert np.array_equal(labels, theirs), os.path.basename(i)
        other, _ = alone.process(frame["xyz"], frame["rgb"])
        differing += int((other != theirs).sum())
    assert differing < 1e-4 * 30 * 640 * 480


def test_pmota_is_finst_evals(sequence):
    cli, truth, result = sequence
    for hand in (False, True):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "m.json")
            subprocess.run([cli, "eval", "--truth", truth, "--result", result, "--json", out] + (["--ignore-hand"] if hand else []),
                           check=True, capture_output=True)
            with open(out) as f:
                want = json.load(f)
        got = finst.pmota(truth, result, ignore_hand=hand)
        assert got["frames"] == want["frames"] == 30
        assert got["per_frame"] == pytest.approx(want["per_frame_pmota"], abs=0, rel=1e-12)
        assert got["mean"] == pytest.approx(want["pmota_mean"], rel=1e-12)
        for key in ("misses", "mismatches", "false_positives", "id_switches"):
            assert got[key] == want[key]
        # A finst sim truth: both readings in one metrics.json, the other one equal to its own run.
        other = finst.pmota(truth, result, ignore_hand=not hand)
        reading = want["hand_scored" if hand else "hand_not_scored"]
        assert reading["pmota_mean"] == pytest.approx(other["mean"], rel=1e-12)
        for key in ("misses", "mismatches", "false_positives", "id_switches"):
            assert reading[key] == other[key]
        assert want["hand_not_scored" if hand else "hand_scored"]["pmota_mean"] == pytest.approx(want["pmota_mean"], rel=1e-12)
    with pytest.raises(finst.Error):
        finst.pmota(truth, os.path.join(truth, "nothing"))


def test_the_example_writes_finst_runs_labels(sequence):
    _, truth, result = sequence
    script = os.path.join(os.path.dirname(__file__), "..", "examples", "individuate.py")
    with tempfile.TemporaryDirectory() as out:
        done = subprocess.run([sys.executable, script, truth, out], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        assert "held between frames" in done.stdout
        for o in frames_of(result):
            saved = np.load(os.path.join(out, os.path.basename(o)[:-4] + ".npy"))
            assert np.array_equal(saved, finst.read_pcd(o)["label"])
        refused = subprocess.run([sys.executable, script, truth, truth], capture_output=True, text=True)
        assert refused.returncode != 0 and "must not be the input" in refused.stderr
