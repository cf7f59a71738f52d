#!/usr/bin/env python3
# The installed finst_node in a ROS graph (docs/ros.md): a bag made from a
# short `finst sim` sequence is played to the node, launched with roslaunch
# from the install prefix against a roscore of the test's own on a free
# loopback port; every valid frame must come back on ~output, ~label_image,
# ~markers and ~objects, with finst run's labels for the same frames. The bag
# also holds three frames the node must skip: one without z, one of another
# size, one stamped before its predecessor. Every process started here is
# stopped through its process group, whatever happens.
# SPDX-License-Identifier: BSD-3-Clause
import argparse
import glob
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np

parser = argparse.ArgumentParser()
parser.add_argument("--finst", required=True, help="the finst command")
parser.add_argument("--prefix", required=True, help="install prefix holding share/finst_ros")
parser.add_argument("--scratch", required=True, help="a folder of the test's own (emptied first)")
args = parser.parse_args()

scratch = os.path.abspath(args.scratch)
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)

with socket.socket() as s:  # a free loopback port for the master
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
os.environ.update({
    "ROS_MASTER_URI": f"http://127.0.0.1:{port}",
    "ROS_IP": "127.0.0.1",
    "ROS_HOME": os.path.join(scratch, "ros_home"),  # logs here, not in the user's ~/.ros
    "ROS_LOG_DIR": os.path.join(scratch, "ros_home", "log"),
    "ROS_PACKAGE_PATH": os.path.join(os.path.abspath(args.prefix), "share"),
})
os.environ.pop("ROS_HOSTNAME", None)

import finst  # noqa: E402  (the module under test's build: PYTHONPATH)
import rosbag  # noqa: E402
import rosgraph  # noqa: E402
import rospy  # noqa: E402
from sensor_msgs.msg import Image, PointCloud2, PointField  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

FRAMES = 30
RESTART_FRAMES = 5
TOPIC = "/camera/depth_registered/points"  # the launch file's default input
FRAME_ID = "camera_rgb_optical_frame"


def check(condition, message):
    if not condition:
        print("FAIL:", message, flush=True)
        sys.exit(1)


def run(*cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


# ---------------------------------------------------------------- the frames, finst run's labels, the bag
seq_dir, run_dir = os.path.join(scratch, "sequence"), os.path.join(scratch, "run")
run(args.finst, "sim", "--scenario", "unstacking", "--seed", "61", "--frames", str(FRAMES), "--output", seq_dir)
run(args.finst, "run", "--input", seq_dir, "--output", run_dir)
inputs = sorted(glob.glob(os.path.join(seq_dir, "*.pcd")))
results = sorted(glob.glob(os.path.join(run_dir, "*.pcd")))
check(len(inputs) == FRAMES and len(results) == FRAMES, f"{len(inputs)} frames, {len(results)} results")


def cloud_message(xyz, rgb, seq, stamp, fields=("x", "y", "z", "rgb")):
    """A PointCloud2 as a camera driver sends it: x y z FLOAT32, rgb a packed FLOAT32."""
    h, w = xyz.shape[:2]
    packed = (rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8) | rgb[..., 2]
    columns = {"x": xyz[..., 0], "y": xyz[..., 1], "z": xyz[..., 2], "rgb": packed.view(np.float32)}
    data = np.stack([columns[f].astype(np.float32) for f in fields], axis=-1)
    m = PointCloud2()
    m.header.seq, m.header.stamp, m.header.frame_id = seq, stamp, FRAME_ID
    m.height, m.width = h, w
    m.fields = [PointField(name=f, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, f in enumerate(fields)]
    m.is_bigendian, m.point_step, m.row_step, m.is_dense = False, 4 * len(fields), 4 * len(fields) * w, False
    m.data = data.tobytes()
    return m


t0 = rospy.Time(1700000000, 0)
bag_path = os.path.join(scratch, "input.bag")
expected = {}  # header.stamp of each valid frame -> frame index (publishers number header.seq anew: not kept)
seq = 0
with rosbag.Bag(bag_path, "w") as bag:
    def write(msg):
        bag.write(TOPIC, msg, t0 + rospy.Duration(0.1 * msg.header.seq))  # played at 10 Hz

    for k, path in enumerate(inputs):
        f = finst.read_pcd(path)
        seq += 1
        stamp = t0 + rospy.Duration(k / 30.0)
        write(cloud_message(f["xyz"], f["rgb"], seq, stamp))
        expected[stamp] = k
        if k == 9:  # no z: logged and skipped
            seq += 1
            write(cloud_message(f["xyz"], f["rgb"], seq, stamp + rospy.Duration(0.001), fields=("x", "y", "rgb")))
        if k == 19:  # another size than the stream's: skipped
            seq += 1
            write(cloud_message(f["xyz"][::2, ::2], f["rgb"][::2, ::2], seq, stamp + rospy.Duration(0.001)))
        if k == 24:  # stamped before the frame before it: late, skipped
            seq += 1
            write(cloud_message(f["xyz"], f["rgb"], seq, stamp - rospy.Duration(0.01)))
    # The bag again from its start, 10 s earlier (as rosbag play -l): a new stream, whose
    # labels are those of a fresh run again.
    for k, path in enumerate(inputs[:RESTART_FRAMES]):
        f = finst.read_pcd(path)
        seq += 1
        stamp = t0 - rospy.Duration(10) + rospy.Duration(k / 30.0)
        write(cloud_message(f["xyz"], f["rgb"], seq, stamp))
        expected[stamp] = k

# ---------------------------------------------------------------- roscore, the node, the recording
processes = []


def start(*cmd, log):
    p = subprocess.Popen(cmd, stdout=open(os.path.join(scratch, log), "w"), stderr=subprocess.STDOUT,
                         start_new_session=True)  # its own process group: stopped with all its children
    processes.append(p)
    return p


def stop(p, timeout=20):
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGINT)
        try:
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def wait_for(condition, seconds, what, alive):
    deadline = time.monotonic() + seconds
    while not condition():
        check(time.monotonic() < deadline,
              f"timed out after {seconds} s waiting for {what() if callable(what) else what}; see {scratch}")
        for p in alive:
            check(p.poll() is None, f"{p.args[0]} ended early (exit {p.returncode}); see {scratch}")
        time.sleep(0.1)


received = {"output": {}, "label_image": {}, "markers": {}, "objects": {}}
try:
    core = start("roscore", "-p", str(port), log="roscore.log")
    master = rosgraph.Master("/finst_bag_test")

    def master_online():
        try:
            return master.is_online()
        except Exception:
            return False

    wait_for(master_online, 30, "roscore", [core])
    # Absurd parameters stop the node at once with finst's message.
    node_exe = os.path.join(os.path.abspath(args.prefix), "lib", "finst_ros", "finst_node")
    for bad, message in [("_queue_size:=0", "~queue_size must be in [1, 10000]"),
                         ("_config:={\"front_end\": {\"lef\": 1}}", "'front_end.lef' is not a parameter"),
                         ("_method:=fastest", "unknown method 'fastest'")]:
        r = subprocess.run([node_exe, "__name:=finst_bad_" + str(len(message)), bad], capture_output=True, text=True,
                           timeout=20)
        check(r.returncode == 1 and message in r.stderr, f"{bad}: exit {r.returncode}, {r.stderr[-500:]}")
    node = start("roslaunch", "finst_ros", "finst.launch", "queue_size:=40", f"sequence:={seq_dir}", log="node.log")

    rospy.init_node("finst_bag_test", disable_signals=True)

    def stamp_of_objects(msg):
        stamp = json.loads(msg.data)["header"]["stamp"]
        return rospy.Time(stamp["secs"], stamp["nsecs"])

    def keep(kind, key):
        return lambda msg: received[kind].setdefault(key(msg), msg)

    subscribers = [
        rospy.Subscriber("/finst/output", PointCloud2, keep("output", lambda m: m.header.stamp), queue_size=100),
        rospy.Subscriber("/finst/label_image", Image, keep("label_image", lambda m: m.header.stamp), queue_size=100),
        rospy.Subscriber("/finst/markers", MarkerArray, keep("markers", lambda m: m.markers[0].header.stamp),
                         queue_size=100),
        rospy.Subscriber("/finst/objects", String, keep("objects", stamp_of_objects), queue_size=100),
    ]
    wait_for(lambda: all(s.get_num_connections() > 0 for s in subscribers), 30, "the node's topics", [core, node])
    play = start("rosbag", "play", "--wait-for-subscribers", "--quiet", bag_path, log="play.log")
    deadline = time.monotonic() + 90
    while play.poll() is None:
        check(time.monotonic() < deadline, "rosbag play did not finish in 90 s")
        check(node.poll() is None, f"the node ended early; see {scratch}/node.log")
        time.sleep(0.1)
    check(play.returncode == 0, f"rosbag play failed; see {scratch}/play.log")
    wait_for(lambda: all(len(r) >= len(expected) for r in received.values()), 60,
             lambda: "the node's last frames (so far " + ", ".join(f"{k} {len(r)}" for k, r in received.items())
             + f" of {len(expected)})",
             [core, node])
    stop(node)

    # ~lazy: subscribed to its input only while something subscribes to an output.
    lazy = start(node_exe, "__name:=finst_lazy", "_lazy:=true", log="lazy.log")

    def input_subscribed():
        return any(t == "/finst_lazy/input" and s for t, s in master.getSystemState()[1])

    wait_for(lambda: any(t == "/finst_lazy/objects" for t, _ in master.getSystemState()[0]), 20, "the lazy node",
             [core, lazy])
    time.sleep(1)
    check(not input_subscribed(), "a lazy node with no subscriber subscribed to its input")
    listener = rospy.Subscriber("/finst_lazy/objects", String, lambda m: None)
    wait_for(input_subscribed, 20, "the lazy node to subscribe to its input", [core, lazy])
    listener.unregister()
    wait_for(lambda: not input_subscribed(), 20, "the lazy node to unsubscribe", [core, lazy])
    stop(lazy)
finally:
    for p in reversed(processes):
        stop(p)

# ---------------------------------------------------------------- what came back
log = open(os.path.join(scratch, "node.log")).read()
summary = [line for line in log.splitlines() if "frames received" in line]
check(summary, "the node printed no summary on shutdown:\n" + log[-3000:])
print(summary[-1])
check(f"{seq} frames received, {FRAMES + RESTART_FRAMES} individuated, 2 skipped" in summary[-1]
      and "1 late" in summary[-1] and "0 dropped" in summary[-1] and "1 restarts" in summary[-1], "the summary's counts")
for kind, r in received.items():
    check(sorted(r) == sorted(expected), f"{kind}: frames stamped {sorted(set(r) ^ set(expected))} differ")

labels_equal = 0
for s, k in sorted(expected.items()):
    out = received["output"][s]
    check(out.header.frame_id == FRAME_ID, f"frame {k}: frame_id {out.header.frame_id}")
    check((out.height, out.width) == (480, 640), f"frame {k}: {out.width} × {out.height}, not organized as it came")
    label_field = [f for f in out.fields if f.name == "label"]
    check(len(label_field) == 1 and label_field[0].datatype == PointField.UINT32, f"frame {k}: no UINT32 label")
    points = np.frombuffer(out.data, dtype=np.uint8).reshape(out.height, out.width, out.point_step)
    labels = points[..., label_field[0].offset:label_field[0].offset + 4].copy().view(np.uint32)[..., 0]
    xyz = points[..., :12].copy().view(np.float32)
    truth_xyz = finst.read_pcd(inputs[k])["xyz"]
    check(np.array_equal(xyz, truth_xyz, equal_nan=True), f"frame {k}: x y z changed on the way")
    theirs = finst.read_pcd(results[k])["label"]
    differ = int(np.count_nonzero(labels != theirs))
    check(differ == 0, f"frame {k}: {differ} of {labels.size} labels differ from finst run's")
    labels_equal += 1

    image = received["label_image"][s]
    check(image.encoding == "32SC1", f"frame {k}: label image encoding {image.encoding}")
    check(np.array_equal(np.frombuffer(image.data, dtype=np.int32).reshape(480, 640), labels.astype(np.int32)),
          f"frame {k}: the label image is not the labels")
    ids = set(np.unique(labels).tolist()) - {0}
    objects = json.loads(received["objects"][s].data)
    check({o["id"] for o in objects["objects"]} == ids, f"frame {k}: ~objects lists {objects['objects']}, labels {ids}")
    for o in objects["objects"]:
        check(o["points"] == int(np.count_nonzero(labels == o["id"])), f"frame {k}: object {o['id']}'s point count")
    markers = received["markers"][s].markers
    check(markers[0].action == markers[0].DELETEALL, f"frame {k}: the markers do not clear the previous frame's")
    check({int(m.text) for m in markers if m.type == m.TEXT_VIEW_FACING} == ids, f"frame {k}: marker IDs")

print(f"ros.bag: {labels_equal} frames ({FRAMES}, then {RESTART_FRAMES} of a restart) came back from the installed "
      f"node with finst run's labels, on each of its four topics")
# One frame's ~objects, for the reader of the logs (docs/ros.md shows one).
with open(os.path.join(scratch, "objects_last_frame.json"), "w") as out:
    out.write(received["objects"][max(expected, key=lambda s: expected[s] if s > t0 else -1)].data + "\n")
# Passed: the frames and bags go (a few hundred MB), the logs stay.
for name in ("input.bag", "sequence", "run"):
    path = os.path.join(scratch, name)
    shutil.rmtree(path) if os.path.isdir(path) else os.remove(path)
