#!/usr/bin/env python3
"""A VirtualMotionCapture-style VMC performer built on python-osc, used as an external peer
by input/tests/vmc_python_peer.rs.

Per frame, like VirtualMotionCapture's ExternalSender: all 55 Unity HumanBodyBones go out in
bundles of 12 Bone/Pos messages (one datagram each); the remainder is nested inside a root
bundle that also carries Root/Pos (14-argument form), Hmd/Con/Tra Pos and Pos/Local, the
controller axis messages (/VMC/Ext/Con active=2 PullTrigger/PullGrip), OK and T; blendshapes
travel in their own bundle (Blend/Val then Blend/Apply). Garbage datagrams are interleaved:
each is built to be exactly one malformed unit for the receiver (undecodable bytes, or one
known address with too few or mistyped arguments).

Prints one JSON line at the end: {"frames": N, "garbage": G, "datagrams": D}.
"""

import argparse
import json
import math
import random
import socket
import time

from pythonosc.osc_bundle_builder import IMMEDIATELY, OscBundleBuilder
from pythonosc.osc_message_builder import OscMessageBuilder

UNITY_BONES = [
    "Hips", "LeftUpperLeg", "RightUpperLeg", "LeftLowerLeg", "RightLowerLeg", "LeftFoot",
    "RightFoot", "Spine", "Chest", "Neck", "Head", "LeftShoulder", "RightShoulder",
    "LeftUpperArm", "RightUpperArm", "LeftLowerArm", "RightLowerArm", "LeftHand", "RightHand",
    "LeftToes", "RightToes", "LeftEye", "RightEye", "Jaw",
    "LeftThumbProximal", "LeftThumbIntermediate", "LeftThumbDistal",
    "LeftIndexProximal", "LeftIndexIntermediate", "LeftIndexDistal",
    "LeftMiddleProximal", "LeftMiddleIntermediate", "LeftMiddleDistal",
    "LeftRingProximal", "LeftRingIntermediate", "LeftRingDistal",
    "LeftLittleProximal", "LeftLittleIntermediate", "LeftLittleDistal",
    "RightThumbProximal", "RightThumbIntermediate", "RightThumbDistal",
    "RightIndexProximal", "RightIndexIntermediate", "RightIndexDistal",
    "RightMiddleProximal", "RightMiddleIntermediate", "RightMiddleDistal",
    "RightRingProximal", "RightRingIntermediate", "RightRingDistal",
    "RightLittleProximal", "RightLittleIntermediate", "RightLittleDistal",
    "UpperChest",
]
BONES_PER_BUNDLE = 12  # VirtualMotionCapture's PACKET_DIV_BONE

# Unity coordinates (left-handed, +X = the performer's right, +Z forward).
HMD = ("LHR-HMD00001", (0.0, 1.5, 0.05))
LEFT_CONTROLLER = ("LHR-CTRL0A1B", (-0.45, 1.2, 0.3))
RIGHT_CONTROLLER = ("LHR-CTRL9Z8Y", (0.45, 1.1, 0.3))
TRACKER = ("LHR-TRK00001", (0.0, 0.95, 0.0))
SIN45 = math.sin(math.pi / 4)


def message(address, *args):
    builder = OscMessageBuilder(address=address)
    for arg in args:
        if isinstance(arg, float):
            builder.add_arg(arg, OscMessageBuilder.ARG_TYPE_FLOAT)
        elif isinstance(arg, int):
            builder.add_arg(arg, OscMessageBuilder.ARG_TYPE_INT)
        else:
            builder.add_arg(arg, OscMessageBuilder.ARG_TYPE_STRING)
    return builder.build()


def bundle(contents):
    builder = OscBundleBuilder(IMMEDIATELY)
    for content in contents:
        builder.add_content(content)
    return builder.build()


def bone_message(name, frame):
    if name == "Hips":
        position = (0.01 * frame, 0.9, 0.0)
    else:
        position = (0.0, 0.1, 0.0)
    if name == "LeftUpperArm":
        # Unity: +90 degrees about +Y turns the left arm (along -X) to point forward (+Z).
        rotation = (0.0, SIN45, 0.0, SIN45)
    else:
        rotation = (0.0, 0.0, 0.0, 1.0)
    return message("/VMC/Ext/Bone/Pos", name, *map(float, position + rotation))


def device(kind, serial, position, local):
    address = f"/VMC/Ext/{kind}/Pos" + ("/Local" if local else "")
    scale = 0.5 if local else 1.0  # raw device space differs; receivers prefer scaled poses
    p = tuple(float(v * scale) for v in position)
    return message(address, serial, *p, 0.0, 0.0, 0.0, 1.0)


def frame_datagrams(frame):
    bones = [bone_message(name, frame) for name in UNITY_BONES]
    full = len(bones) - len(bones) % BONES_PER_BUNDLE
    datagrams = [bundle(bones[i:i + BONES_PER_BUNDLE]).dgram for i in range(0, full, BONES_PER_BUNDLE)]
    root = [message("/VMC/Ext/Root/Pos", "root", 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
                    1.0, 1.0, 1.0, 0.0, 0.0, 0.0)]
    root.append(bundle(bones[full:]))  # leftover bones, nested
    for local in (False, True):
        root.append(device("Hmd", *HMD, local))
        root.append(device("Con", *LEFT_CONTROLLER, local))
        root.append(device("Con", *RIGHT_CONTROLLER, local))
        root.append(device("Tra", *TRACKER, local))
    root.append(message("/VMC/Ext/Con", 2, "PullTrigger", 1, 0, 1, 0.75, 0.0, 0.0))
    root.append(message("/VMC/Ext/Con", 2, "PullTrigger", 0, 0, 1, 0.25, 0.0, 0.0))
    root.append(message("/VMC/Ext/Con", 2, "PullGrip", 1, 0, 1, 0.5, 0.0, 0.0))
    root.append(message("/VMC/Ext/Con", 1, "ClickMenu", 0, 0, 0, 0.0, 0.0, 0.0))
    root.append(message("/VMC/Ext/Setting/Color", 0.0, 1.0, 0.0, 1.0))  # unknown to us: ignored
    root.append(message("/VMC/Ext/OK", 1, 3, 0, 1))
    root.append(message("/VMC/Ext/T", float(frame) / 60.0))
    datagrams.append(bundle(root).dgram)
    blend = [message("/VMC/Ext/Blend/Val", "Joy", 0.8), message("/VMC/Ext/Blend/Val", "A", 0.3),
             message("/VMC/Ext/Blend/Apply")]
    datagrams.append(bundle(blend).dgram)
    return datagrams


def garbage(rng, index):
    """One datagram the receiver must count as exactly one malformed unit."""
    kind = index % 6
    if kind == 0:  # random bytes that cannot start an OSC packet ('/' or '#')
        return bytes([rng.randrange(0, 0x23)]) + bytes(rng.randrange(256) for _ in range(rng.randrange(0, 200)))
    if kind == 1:  # a bundle whose element claims more bytes than the datagram holds
        whole = bundle([bone_message("Head", 0)]).dgram
        return whole[:16 + 4 + rng.randrange(1, 40)]
    if kind == 2:  # too few arguments
        return message("/VMC/Ext/Bone/Pos", "Hips", 1.0).dgram
    if kind == 3:  # floats sent as strings
        return message("/VMC/Ext/Bone/Pos", "Hips", "0", "1", "0", "0", "0", "0", "1").dgram
    if kind == 4:  # active as a float
        return message("/VMC/Ext/Con", 2.0, "PullTrigger", 1, 0, 1, 1.0, 0.0, 0.0).dgram
    return message("/VMC/Ext/Root/Pos", "root", 0, 0, 0, 0, 0, 0, 1).dgram  # ints for floats


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=39539)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--garbage", type=int, default=1000)
    parser.add_argument("--interval", type=float, default=0.0005, help="seconds between datagrams")
    parser.add_argument("--seed", type=int, default=5)
    args = parser.parse_args()

    rng = random.Random(args.seed)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    target = (args.host, args.port)
    per_frame = -(-args.garbage // max(args.frames, 1))
    sent = 0
    garbage_sent = 0
    for frame in range(args.frames):
        for datagram in frame_datagrams(frame):
            # Garbage goes between the datagrams of a frame, so a frame's bones are split by it.
            for _ in range(min(per_frame // 6 + 1, args.garbage - garbage_sent)):
                sock.sendto(garbage(rng, garbage_sent), target)
                garbage_sent += 1
                sent += 1
                time.sleep(args.interval)
            sock.sendto(datagram, target)
            sent += 1
            time.sleep(args.interval)
    while garbage_sent < args.garbage:
        sock.sendto(garbage(rng, garbage_sent), target)
        garbage_sent += 1
        sent += 1
        time.sleep(args.interval)
    print(json.dumps({"frames": args.frames, "garbage": garbage_sent, "datagrams": sent}))


if __name__ == "__main__":
    main()
