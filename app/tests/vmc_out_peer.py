#!/usr/bin/env python3
"""A VMC receiver built on python-osc, the external peer of app/tests/vmc_out.rs: it listens
where `pliant serve --headless --vmc-out` sends, parses every datagram with python-osc's
packet parser (so bundles and their order are python-osc's reading, not pliant's) and
reports what a receiving app would get.

Prints "ready" once bound, then one JSON line when done: datagram count and largest size,
the bone names, the root messages, the blendshape names with their largest weight, how many
frames (one per /VMC/Ext/T) carried an Apply after all their Blend/Val messages, and any
datagram python-osc could not parse.

Stops after --seconds, or earlier once --frames frames have arrived with --want NAME at a
weight of at least 0.99.
"""

import argparse
import json
import socket
import sys
import time

from pythonosc.osc_packet import OscPacket, ParseError


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--want", default="Joy")
    args = parser.parse_args()

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", args.port))
    sock.settimeout(0.2)
    print("ready", flush=True)

    report = {
        "datagrams": 0,
        "max_datagram": 0,
        "unparsed": 0,
        "bones": [],
        "root": 0,
        "root_args": 0,
        "blend": {},
        "applies": 0,
        "frames": 0,
        "frames_applied_after_values": 0,
        "ok": 0,
    }
    bones = set()
    values_pending = False
    applied_in_frame = False
    frames_wanted = 0
    deadline = time.monotonic() + args.seconds
    while time.monotonic() < deadline:
        try:
            datagram, _ = sock.recvfrom(65536)
        except socket.timeout:
            continue
        report["datagrams"] += 1
        report["max_datagram"] = max(report["max_datagram"], len(datagram))
        try:
            messages = [timed.message for timed in OscPacket(datagram).messages]
        except ParseError:
            report["unparsed"] += 1
            continue
        for message in messages:
            address, params = message.address, message.params
            if address == "/VMC/Ext/Bone/Pos" and params:
                bones.add(params[0])
            elif address == "/VMC/Ext/Root/Pos":
                report["root"] += 1
                report["root_args"] = len(params)
            elif address == "/VMC/Ext/Blend/Val" and len(params) >= 2:
                name, weight = params[0], float(params[1])
                report["blend"][name] = max(report["blend"].get(name, 0.0), weight)
                values_pending = True
                applied_in_frame = False
            elif address == "/VMC/Ext/Blend/Apply":
                report["applies"] += 1
                applied_in_frame = values_pending
                values_pending = False
            elif address == "/VMC/Ext/OK":
                report["ok"] += 1
            elif address == "/VMC/Ext/T":
                report["frames"] += 1
                if applied_in_frame and not values_pending:
                    report["frames_applied_after_values"] += 1
                applied_in_frame = False
                if report["blend"].get(args.want, 0.0) >= 0.99:
                    frames_wanted += 1
        if frames_wanted >= args.frames:
            break
    report["bones"] = sorted(bones)
    json.dump(report, sys.stdout)
    print(flush=True)


if __name__ == "__main__":
    main()
