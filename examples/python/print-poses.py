#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Print the poses and moves a gst-mocap pipeline posts on its bus.

An application in Python that needs nothing of gst-mocap but its elements: it runs a pipeline,
reads the ``pose`` element messages treefilter posts for every frame (its post-messages
property) and the ``gesture`` messages gesture posts for every move it recognises, and prints
them: the frame's time, the tracking state, the confidence and a few joints (3D in mm, camera
frame: x right, y down, z forward; 2D in pixels of the frame); the move's name, confidence and
start. docs/applications.md lists every field of both messages.

The default pipeline, a person performing the game's moves (models/motions/moves/all-moves.bvh):

    mocapsrc motion=... lead-in=1 ! video/x-raw,width=320,height=240 ! bgsubtract ! \\
        silpyramid ! treefilter post-messages=true ! gesture ! fakesink

Run it from the top of a build tree (the plugin in build/gst-plugin, the data in models/):

    . pipelines/env.sh                      # GST_PLUGIN_PATH and MOCAP_DATA_DIR
    build/libcore/mocap-tree build          # the default tree, once (~15 s)
    python3 examples/python/print-poses.py
    python3 examples/python/print-poses.py --frames 60 --joints Head,RightHand
    python3 examples/python/print-poses.py --motion models/motions/cmu/13_29.bvh \\
        --tree my-tree.mtree
    python3 examples/python/print-poses.py v4l2src ! videoconvert ! bgsubtract ! \\
        silpyramid ! treefilter ! gesture ! fakesink

A pipeline given on the command line is in gst-launch-1.0 syntax; --motion and --tree then
apply to its mocapsrc and treefilter elements. --frames stops after that many poses, as
Ctrl-C does: by ending the stream, so that every element finishes what it was doing.

Needs PyGObject and GStreamer's introspection data (Debian: python3-gi gir1.2-gstreamer-1.0).

Exit status: 0 at the end of the stream, 1 when the pipeline fails (the error is printed),
2 on bad usage.
"""

import argparse
import os
import signal
import sys
from pathlib import Path

import gi

gi.require_version("Gst", "1.0")
from gi.repository import GLib, GObject, Gst  # noqa: E402  (after require_version)

# The 27 joints in the order of the messages' arrays: GstMocapJoint, from the skeleton table
# libcore/body/skeleton_table.h (installed as <gst/mocap/mocap-skeleton.h>).
JOINT_NAMES = (
    "Hips", "LowerBack", "Spine", "Spine1", "Neck", "Neck1", "Head",
    "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftFingerBase", "LeftHandFinger1",
    "RightShoulder", "RightArm", "RightForeArm", "RightHand", "RightFingerBase",
    "RightHandFinger1",
    "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
    "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase",
)
DEFAULT_JOINTS = "Head,LeftHand,RightHand,LeftFoot,RightFoot"

DEFAULT_PIPELINE = (
    "mocapsrc lead-in=1 ! video/x-raw,width=320,height=240 ! bgsubtract ! silpyramid ! "
    "treefilter post-messages=true ! gesture ! fakesink"
)


def default_motion():
    """The game's moves, in the data directory the elements use ($MOCAP_DATA_DIR), else in the
    source tree this example belongs to."""
    data = os.environ.get("MOCAP_DATA_DIR") or Path(__file__).resolve().parents[2] / "models"
    return str(Path(data) / "motions" / "moves" / "all-moves.bvh")


def format_time(ns):
    """A GstClockTime (ns) as h:mm:ss.mmm, like GST_TIME_FORMAT but to the millisecond."""
    if ns == Gst.CLOCK_TIME_NONE:
        return "-:--:--.---"
    seconds, ms = divmod(ns // Gst.MSECOND, 1000)
    minutes, seconds = divmod(seconds, 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02}:{seconds:02}.{ms:03}"


def array_field(structure, name):
    """A GstValueArray field as a list.

    PyGObject cannot convert a GstValueArray itself; Gst.Structure.get_array() gives it as a
    GValueArray, which PyGObject converts to a list when it is held in a GValue.
    """
    found, array = structure.get_array(name)
    if not found:
        raise KeyError(f"{structure.get_name()} message without a {name} array")
    return GObject.Value(GObject.ValueArray, array).get_value()


class BusPrinter:
    """Prints the pose and gesture messages of a pipeline's bus until the stream ends."""

    def __init__(self, pipeline, loop, joints, max_frames):
        self.pipeline = pipeline
        self.loop = loop
        self.joints = joints            # indices into JOINT_NAMES
        self.max_frames = max_frames    # 0: all
        self.frames = 0
        self.with_pose = 0
        self.moves = 0
        self.exit_status = 0
        self.ending = False

    def on_message(self, _bus, message):
        if message.type == Gst.MessageType.ELEMENT and not self.ending:
            if message.has_name("pose"):
                self.print_pose(message.get_structure())
            elif message.has_name("gesture"):
                self.print_gesture(message.get_structure())
        elif message.type == Gst.MessageType.WARNING:
            warning, _debug = message.parse_warning()
            print(f"warning from {message.src.get_name()}: {warning.message}", file=sys.stderr)
        elif message.type == Gst.MessageType.ERROR:
            error, debug = message.parse_error()
            print(f"error from {message.src.get_name()}: {error.message}", file=sys.stderr)
            if debug:
                print(f"  {debug}", file=sys.stderr)
            self.exit_status = 1
            self.loop.quit()
        elif message.type == Gst.MessageType.EOS:
            print(f"end of stream: {self.frames} frames, {self.with_pose} with a pose, "
                  f"{self.moves} moves")
            self.loop.quit()

    def print_pose(self, s):
        self.frames += 1
        _, timestamp = s.get_uint64("timestamp")
        joints_3d = array_field(s, "joints-3d")
        line = f"{format_time(timestamp)}  pose     {s.get_string('state'):<12}"
        if not joints_3d:
            print(line)             # lost: no pose, the arrays are empty
        else:
            self.with_pose += 1
            if len(joints_3d) != 3 * len(JOINT_NAMES):
                raise ValueError(f"{len(joints_3d) // 3} joints in a pose message, "
                                 f"not {len(JOINT_NAMES)}")
            _, confidence = s.get_double("confidence")
            _, node = s.get_uint("node")
            root = array_field(s, "root")
            print(f"{line}  confidence {confidence:.2f}  node {node}  body {s.get_string('body')}"
                  f"  root {root[0]:.0f} {root[1]:.0f} {root[2]:.0f} mm")
            joints_2d = array_field(s, "joints-2d")
            for j in self.joints:
                x, y, z = joints_3d[3 * j:3 * j + 3]
                u, v = joints_2d[2 * j:2 * j + 2]
                print(f"    {JOINT_NAMES[j]:<16} {x:7.0f} {y:7.0f} {z:7.0f} mm"
                      f"  {u:6.1f} {v:6.1f} px")
            occluded = array_field(s, "occluded")
            if occluded:
                print(f"    occluded: {', '.join(occluded)}")
        if self.frames == self.max_frames:
            self.end_stream()

    def print_gesture(self, s):
        self.moves += 1
        _, timestamp = s.get_uint64("timestamp")
        _, start = s.get_uint64("start")
        _, confidence = s.get_double("confidence")
        print(f"{format_time(timestamp)}  gesture  {s.get_string('name'):<18}"
              f"confidence {confidence:.2f}  started {format_time(start)}")

    def end_stream(self):
        """Ends the stream as gst-launch-1.0 -e does, and prints nothing more of it."""
        self.ending = True
        self.pipeline.send_event(Gst.Event.new_eos())
        return GLib.SOURCE_CONTINUE     # as a signal handler: stay installed


def elements_of(pipeline, factory_name):
    """The elements of `pipeline` (in any bin) made by the factory `factory_name`."""
    found = []
    iterator = pipeline.iterate_recurse()
    while True:
        result, element = iterator.next()
        if result == Gst.IteratorResult.RESYNC:
            found.clear()
            iterator.resync()
        elif result != Gst.IteratorResult.OK:
            return found
        elif element.get_factory() and element.get_factory().get_name() == factory_name:
            found.append(element)


def set_on_all(pipeline, factory_name, prop, value, option):
    elements = elements_of(pipeline, factory_name)
    if not elements:
        sys.exit(f"{option}: the pipeline has no {factory_name}")
    for element in elements:
        element.set_property(prop, value)


def parse_args():
    parser = argparse.ArgumentParser(
        description="Print the pose and gesture messages of a gst-mocap pipeline.")
    parser.add_argument("--motion", metavar="BVH",
                        help="the clip mocapsrc plays (default: the game's moves, "
                             "motions/moves/all-moves.bvh)")
    parser.add_argument("--tree", metavar="FILE",
                        help="treefilter's tree (default: the body's tree where mocap-tree "
                             "build writes it)")
    parser.add_argument("--frames", type=int, default=0, metavar="N",
                        help="stop after N frames (default: at the end of the stream)")
    parser.add_argument("--joints", default=DEFAULT_JOINTS, metavar="NAMES",
                        help=f"the joints to print, comma-separated (default: {DEFAULT_JOINTS})")
    parser.add_argument("pipeline", nargs="*",
                        help="a pipeline in gst-launch-1.0 syntax (default: mocapsrc through "
                             "treefilter and gesture)")
    args = parser.parse_args()
    if args.frames < 0:
        parser.error("--frames must be 0 or more")
    try:
        args.joints = [JOINT_NAMES.index(name) for name in args.joints.split(",")]
    except ValueError:
        parser.error(f"--joints: the joints are {', '.join(JOINT_NAMES)}")
    return args


def main():
    args = parse_args()
    Gst.init(None)
    custom = bool(args.pipeline)
    try:
        pipeline = Gst.parse_launch(" ".join(args.pipeline) if custom else DEFAULT_PIPELINE)
    except GLib.Error as e:
        print(f"bad pipeline: {e.message}", file=sys.stderr)
        return 1
    if args.motion or not custom:
        set_on_all(pipeline, "mocapsrc", "motion", args.motion or default_motion(), "--motion")
    if args.tree:
        set_on_all(pipeline, "treefilter", "tree", args.tree, "--tree")

    loop = GLib.MainLoop()
    printer = BusPrinter(pipeline, loop, args.joints, args.frames)
    bus = pipeline.get_bus()
    bus.add_signal_watch()
    bus.connect("message", printer.on_message)
    GLib.unix_signal_add(GLib.PRIORITY_DEFAULT, signal.SIGINT, printer.end_stream)

    # An element that cannot start (a missing tree, say) posts an ERROR, which the loop prints.
    if (pipeline.set_state(Gst.State.PLAYING) == Gst.StateChangeReturn.FAILURE
            and not bus.have_pending()):
        print("the pipeline does not start", file=sys.stderr)
        printer.exit_status = 1
    else:
        loop.run()
    pipeline.set_state(Gst.State.NULL)
    bus.remove_signal_watch()
    return printer.exit_status


if __name__ == "__main__":
    sys.exit(main())
