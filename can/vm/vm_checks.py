#!/usr/bin/python3
"""emb-node on a real kernel's vcan: the checks of ci/can-vm-test (issue 6, spec CAN-xxx).

Runs inside the QEMU guest (chroot into the host's read-only filesystem) or directly on a host whose
kernel has vcan. Drives emb-node as the master would, with Python's own SocketCAN sockets (an
encoder independent of the node's C++ one: signal positions and scales are read from spec/emb.dbc
by dbc.py, the E2E CRC and the SecOC MAC are computed here), and records the bus with candump -L.
Prints one PASS/FAIL line per check, writes the figures to
<out>/vm_checks.json, exits 1 when any check failed.
"""
import argparse
import json
import math
import multiprocessing as mp
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

# Imported here, before anything is timed: its first import pages the OpenSSL bindings in over 9p,
# and guest time runs ahead while the host serves those reads (a 60 s "calibration" in one run).
from cryptography.hazmat.primitives import cmac
from cryptography.hazmat.primitives.ciphers import algorithms

CHECKS = ["bad_arguments", "calibrate", "apply_20kN", "reject_bad_crc", "reject_repeated_counter",
          "reject_jumped_counter", "reject_wrong_dlc", "reject_unknown_mode", "reject_out_of_range",
          "release_clearance", "command_loss_deadline", "flood", "secoc_replay", "secoc_masquerade",
          "secoc_delayed_stream", "sigint_release", "sigint_in_fault"]

import dbc  # noqa: E402  (next to this file)

DBC = dbc.load()
CMD, STATUS, DIAG_MSG = DBC["BrakeCommand"], DBC["BrakeStatus"], DBC["BrakeDiag"]
CMD_ID, STATUS_ID, DIAG_ID, SYNC_ID = CMD.id, STATUS.id, DIAG_MSG.id, DBC["BrakeFreshnessSync"].id
# SecOC (can/include/emb/can/secoc.hpp), written out here independently: AES-128-CMAC from
# python3-cryptography over CAN id (2 bytes, low first) || bytes 1-3 || FV (4 bytes, big-endian);
# the frame carries FV & 0xFF in byte 4 and the MAC's first 3 bytes in bytes 5-7. A fresh key per run.
KEY = os.urandom(16)
NONE, APPLY, RELEASE, RESET, CALIBRATE = 0, 1, 2, 3, 4
ST_NAMES = ["INIT", "CALIBRATING", "RELEASED", "GAP_ELIMINATION", "FORCE_TRACKING", "GAP_RECOVERY", "FAULT"]
MON_COMMAND = 9
CAN_FMT = "=IB3x8s"


def crc8(data, crc=0x00):
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def protect(can_id, payload, counter):
    """E2E Profile 1, Data ID = CAN id, mode BOTH: CRC byte 0, counter low nibble of byte 1."""
    d = bytearray(payload)
    d[1] = (d[1] & 0xF0) | (counter % 15)
    d[0] = crc8(bytes(d[1:]), crc8(bytes([can_id & 0xFF, can_id >> 8])))
    return bytes(d)


def cmac3(key, msg):
    c = cmac.CMAC(algorithms.AES(key))
    c.update(msg)
    return c.finalize()[:3]


def command(mode, target_N, counter, fv, key=None):
    d = bytearray(8)
    CMD["Counter"].put(d, counter % 15)
    CMD["Mode"].put(d, mode)
    CMD["TargetForce"].put(d, target_N)
    CMD["FreshnessValue"].put(d, fv & 0xFF)
    mac = cmac3(key or KEY, bytes([CMD_ID & 0xFF, CMD_ID >> 8]) + bytes(d[1:4]) + fv.to_bytes(4, "big"))
    CMD["Mac"].put(d, int.from_bytes(mac, "little"))
    return protect(CMD_ID, d, counter)


def sync(fv):
    d = bytearray(8)
    SYNC = DBC["BrakeFreshnessSync"]
    SYNC["FreshnessValue"].put(d, fv)
    mac = cmac3(KEY, bytes([SYNC_ID & 0xFF, SYNC_ID >> 8]) + fv.to_bytes(4, "big"))
    SYNC["Mac"].put(d, int.from_bytes(mac, "little"))
    d[0] = crc8(bytes(d[1:]), crc8(bytes([SYNC_ID & 0xFF, SYNC_ID >> 8])))
    return bytes(d)


# The status keys the checks use, by DBC signal (a unit suffix where the signal has one).
STATUS_KEYS = {"State": "state", "CanError": "can_error", "MeasuredForce": "force_N", "TargetForce": "target_N",
               "Clearance": "clearance_mm", "Faults": "faults", "MotorCurrent": "current_A"}


def decode_status(d):
    s = {key: STATUS[sig].get(d) for sig, key in STATUS_KEYS.items()}
    s["crc_ok"] = d[0] == crc8(d[1:], crc8(bytes([STATUS_ID & 0xFF, STATUS_ID >> 8])))
    return s


def diag_key(sig):
    """RxCrc -> rx_crc; a signal with a unit gets it as a suffix (JitterP50 -> jitter_p50_us)."""
    unit = {"us": "_us", "rad": "_rad", "N": "_N"}.get(sig.unit, "")
    return dbc.snake(sig.name) + unit


# Page -> the keys on it (pages 1 and 6: the rejection counters the checks sum).
DIAG = {page: [diag_key(s) for s in DIAG_MSG.page(page)] for page in range(16) if DIAG_MSG.page(page)}


def decode_diag(d, diag):
    page = DIAG_MSG["Page"].get(d)
    for sig in DIAG_MSG.page(page):
        diag[diag_key(sig)] = sig.get(d)


INJECT = ["", "bad_crc", "repeated_counter", "jumped_counter", "wrong_dlc", "unknown_mode", "out_of_range",
          "replay", "masquerade"]


def sender(iface, mode, target, inject, sending, stop, last_sent, max_gap, delayed):
    """The master's 10 ms BrakeCommand task, in its own process (no GIL shared with the listener),
    on absolute deadlines at real-time priority, as a master ECU would send."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(40))
    except OSError:
        pass
    tx = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    tx.bind((iface,))
    counter, last_frame, prev = 0, command(NONE, 0, 0, 0), None
    # The FV is the master's time in 10 ms periods, the index of the send slot (secoc.hpp): it
    # advances while the master is silent or stalled. A per-frame count instead fell behind the clock
    # after the first stall, and the node then found every frame later than its FV's schedule (stale) for good.
    history = []  # (fv, counter, frame) of the genuine frames, for the attacks below
    t_start = t = time.monotonic()
    fv_sent = 0
    while not stop.value:
        t += 0.010
        delay = t - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        else:  # behind: skip to the next slot on the grid, so that the FV stays the slot's index
            t = t_start + math.ceil((time.monotonic() - t_start) / 0.010) * 0.010
        # The send slot's index, from the deadline (not from the wake-up, which may come late in the
        # slot: then frames read up to a period late against the schedule of an early one).
        fv = 1000 + int(round((t - t_start) / 0.010))
        if fv <= fv_sent:
            continue
        if not sending.value:
            prev = None
            continue
        if fv // 10 != fv_sent // 10:  # BrakeFreshnessSync every 100 ms, with the FV of the last command
            tx.send(struct.pack(CAN_FMT, SYNC_ID, 8, sync(fv_sent if fv_sent else fv - 1)))
        with inject.get_lock():
            inj = INJECT[inject.value]
            inject.value = 0
        frame, dlc = command(mode.value, target.value, counter, fv), 8
        if inj == "replay":
            # A frame recorded 1.5 s ago (at another target) whose E2E counter is the one due now.
            old = [h for h in history if h[1] == counter and fv - h[0] >= 150]
            if old:
                tx.send(struct.pack(CAN_FMT, CMD_ID, 8, old[0][2]))
            inj = ""
        elif inj == "masquerade":
            # A second master without the key: right counter, right FV, 28.5 kN.
            tx.send(struct.pack(CAN_FMT, CMD_ID, 8, command(APPLY, 28500, counter, fv, key=bytes(16))))
            inj = ""
        if inj == "bad_crc":
            frame = bytes([frame[0] ^ 0x5A]) + frame[1:]
        elif inj == "repeated_counter":
            frame = last_frame
        elif inj == "jumped_counter":
            frame = command(mode.value, target.value, counter + 5, fv)
        elif inj == "wrong_dlc":
            frame, dlc = frame[:5], 5
        elif inj == "unknown_mode":
            d = bytearray(frame)
            d[1] = (d[1] & 0x0F) | (9 << CMD["Mode"].start - 8)  # mode 9: beyond the DBC's range 0..4
            frame = protect(CMD_ID, d, counter)
        elif inj == "out_of_range":
            d = bytearray(frame)
            CMD["TargetForce"].put(d, CMD["TargetForce"].hi + CMD["TargetForce"].scale)  # one step past 28500 N
            frame = protect(CMD_ID, d, counter)
        tx.send(struct.pack(CAN_FMT, CMD_ID, dlc, frame.ljust(8, b"\0")))
        fv_sent = fv
        if not inj:
            history.append((fv, counter, frame))
            del history[:-400]
        if delayed.value and len(history) > 15:
            # A duplicate stream: every genuine frame again, 2..14 periods late (cycling).
            lag = 2 + fv % 13
            tx.send(struct.pack(CAN_FMT, CMD_ID, 8, history[-1 - lag][2]))
        counter = (counter + 1) % 15
        if not inj:
            last_frame = frame
        now = time.monotonic()
        if prev is not None:
            max_gap.value = max(max_gap.value, now - prev)
        prev = now
        last_sent.value = now


class Master:
    """Sends BrakeCommand every 10 ms (a child process); listens to BrakeStatus/BrakeDiag."""

    def __init__(self, iface):
        self.rx = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
        flt = struct.pack("=II", STATUS_ID, 0x7FF) + struct.pack("=II", DIAG_ID, 0x7FF)
        self.rx.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, flt)
        self.rx.bind((iface,))
        self.rx.settimeout(0.2)
        self._mode, self._target = mp.Value("i", NONE), mp.Value("d", 0.0)
        self._inject, self._sending = mp.Value("i", 0), mp.Value("i", 1)
        self._stop, self._last_sent, self._max_gap = mp.Value("i", 0), mp.Value("d", 0.0), mp.Value("d", 0.0)
        self._delayed = mp.Value("i", 0)
        self.status, self.diag, self.status_log = None, {}, []
        self.lock = threading.Lock()
        self.stop = False
        self.proc = mp.Process(target=sender, daemon=True,
                               args=(iface, self._mode, self._target, self._inject, self._sending, self._stop,
                                     self._last_sent, self._max_gap, self._delayed))
        self.proc.start()
        threading.Thread(target=self._recv, daemon=True).start()

    @property
    def last_sent(self):
        return self._last_sent.value

    @property
    def max_gap(self):
        return self._max_gap.value

    def sending(self, on):
        self._sending.value = 1 if on else 0

    def inject_and_watch(self, kind, counter):
        """One injected frame: the diagnosis counter before and after, and the targets and states
        BrakeStatus showed in the 0.35 s after it."""
        before = self.snapshot()[1].get(counter, 0)
        t_inj = time.monotonic()
        self.inject(kind)
        time.sleep(0.35)
        after = self.snapshot()[1].get(counter, 0)
        window = self.statuses_since(t_inj)
        return before, after, {x["target_N"] for x in window}, {ST_NAMES[x["state"]] for x in window}

    def delayed_stream(self, on):
        self._delayed.value = 1 if on else 0

    def inject(self, kind):
        with self._inject.get_lock():
            self._inject.value = INJECT.index(kind)

    def close(self):
        self.stop = True
        self._stop.value = 1
        self.proc.join(2)

    def _recv(self):
        while not self.stop:
            try:
                raw = self.rx.recv(16)
            except (socket.timeout, OSError):
                continue
            can_id, dlc, data = struct.unpack(CAN_FMT, raw)
            now = time.monotonic()
            if can_id == STATUS_ID and dlc == 8:
                s = decode_status(data)
                s["t"] = now
                with self.lock:
                    self.status = s
                    self.status_log.append(s)
            elif can_id == DIAG_ID and dlc == 8:
                with self.lock:
                    decode_diag(data, self.diag)

    def set(self, mode, target=0.0):
        with self._mode.get_lock():
            self._target.value = float(target)
            self._mode.value = mode

    def snapshot(self):
        with self.lock:
            return dict(self.status or {}), dict(self.diag)

    def wait(self, pred, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            s, d = self.snapshot()
            if s and pred(s, d):
                return s
            time.sleep(0.005)
        return None

    def statuses_since(self, t0):
        with self.lock:
            return [s for s in self.status_log if s["t"] >= t0]


class Results:
    def __init__(self):
        self.checks, self.figures = [], {}

    def check(self, name, ok, detail):
        assert name in CHECKS, name
        self.checks.append({"check": name, "passed": bool(ok), "detail": detail})
        print(f"can-vm-test: {'PASS' if ok else 'FAIL'} {name}: {detail}", flush=True)


def run_node(node, args, out):
    os.makedirs(out, exist_ok=True)
    log = open(os.path.join(out, "emb-node.log"), "w")
    return subprocess.Popen([node] + args, stdout=log, stderr=subprocess.STDOUT), log


def log_times(path, needle):
    times = []
    for line in open(path):
        if needle in line and line.startswith("t="):
            times.append(float(line.split()[0][2:]))
    return times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--node", required=True)
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--out", required=True)
    ap.add_argument("--flood-s", type=float, default=5.0)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    # Logs are written to a local tmpfs while the node runs and copied to --out at the end: writes
    # through the VM's 9p share stall the writer under emulation.
    final_out = a.out
    a.out = tempfile.mkdtemp(prefix="emb-can-vm-")
    R = Results()

    # Guest time runs ahead while the host serves 9p reads (icount, sleep=off): the first start of
    # emb-node, which pages it in over 9p, can take tens of guest seconds on a busy host. So the
    # binary is paged in once here, and these short runs have no guest-side timeout at all; the
    # host's timeout around QEMU (ci/can-vm-test) is what bounds a hang (issue 12 item 15: the
    # bad-arguments check timed out after 30 guest seconds while the VM ran 14 host seconds).
    subprocess.run([a.node, "--help"], capture_output=True)
    bad = []
    for args, want in ((["--iface", a.iface, "--node-id", "9"], "--node-id"),
                       (["--iface", "nosuch0", "--no-secoc"], "no interface 'nosuch0'"),
                       (["--iface", "lo", "--no-secoc"], "'lo' is not a CAN interface"),
                       (["--iface", a.iface, "--period-ms", "abc"], "period-ms")):
        p = subprocess.run([a.node] + args, capture_output=True, text=True)
        lines = [x for x in p.stderr.splitlines() if x.strip()]
        if p.returncode != 2 or len(lines) != 1 or want not in lines[0]:
            bad.append(f"{args}: exit {p.returncode}, stderr {p.stderr!r}")
    R.check("bad_arguments", not bad, "; ".join(bad) or "4 bad invocations: one error line each, exit 2")

    if (os.cpu_count() or 1) >= 2:
        os.sched_setaffinity(0, {0})  # inherited by candump, cangen and the master
    dump_f = open(os.path.join(a.out, "candump.log"), "w")
    dump = subprocess.Popen(["candump", "-L", a.iface], stdout=dump_f)
    # With two CPUs the control loop gets CPU 1 to itself and everything else (master, candump, the
    # flood and the kernel's softirq work they cause) stays on CPU 0, as an ECU would isolate it.
    pin = ["--cpu", "1"] if (os.cpu_count() or 1) >= 2 else []
    if pin:
        os.sched_setaffinity(0, {0})
    key_file = os.path.join(a.out, "secoc.key")
    with open(key_file, "w") as kf:
        kf.write(KEY.hex() + "\n")
    secoc = ["--secoc-key-file", key_file]  # SecOC on, with this run's key
    node, node_log = run_node(a.node, ["--iface", a.iface, "--controller", "vuf-pid", "--rt-priority", "50"]
                              + pin + secoc, a.out)
    m = Master(a.iface)
    try:
        t0 = time.monotonic()
        m.set(CALIBRATE)
        s = m.wait(lambda s, d: s["state"] == 2, 90)
        R.check("calibrate", s is not None and s["faults"] == 0,
                f"RELEASED after {time.monotonic() - t0:.2f} s, faults {(s or {}).get('faults', -1):#x}, "
                f"contact angle {m.snapshot()[1].get('contact_angle_rad', float('nan')):.3f} rad")

        m.set(APPLY, 20000)
        t_apply = time.monotonic()
        s = m.wait(lambda s, d: s["state"] == 4, 5)
        time.sleep(1.5)
        settled = [x["force_N"] for x in m.statuses_since(time.monotonic() - 0.5)]
        mean = sum(settled) / max(1, len(settled))
        worst = max((abs(f - 20000) for f in settled), default=1e9)
        R.figures["settled_force_N"] = round(mean, 1)
        R.figures["settled_force_worst_dev_N"] = worst
        R.check("apply_20kN", s is not None and worst <= 400,
                f"FORCE_TRACKING {s['t'] - t_apply if s else float('nan'):.3f} s after the command; settled "
                f"force mean {mean:.0f} N, worst deviation {worst:.0f} N over 0.5 s (band 400 N)")

        for kind, counter, check in (("bad_crc", "rx_crc", "reject_bad_crc"),
                                     ("repeated_counter", "rx_repeated", "reject_repeated_counter"),
                                     ("jumped_counter", "rx_sequence", "reject_jumped_counter"),
                                     ("wrong_dlc", "rx_dlc", "reject_wrong_dlc"),
                                     ("unknown_mode", "rx_mode", "reject_unknown_mode"),
                                     ("out_of_range", "rx_range", "reject_out_of_range")):
            before, after, targets, states = m.inject_and_watch(kind, counter)
            # A jumped counter also makes the next genuine frame out of sequence (the receiver
            # resyncs on it; can/README.md), so that counter may rise by 2.
            want = (1, 2) if kind == "jumped_counter" else (1,)
            R.check(check, after - before in want and targets == {20000} and states == {"FORCE_TRACKING"},
                    f"{counter} {before} -> {after}; targets seen {sorted(targets)}; states {sorted(states)}")

        m.set(RELEASE)
        s = m.wait(lambda s, d: s["state"] == 2, 5)
        time.sleep(0.1)
        s2 = m.snapshot()[0]
        R.figures["released_clearance_mm"] = s2.get("clearance_mm")
        R.check("release_clearance", s is not None and abs(s2["clearance_mm"] - 1.0) <= 0.02,
                f"RELEASED, clearance {s2.get('clearance_mm', float('nan')):.2f} mm (1 +/- 0.02)")

        m.set(APPLY, 15000)
        m.wait(lambda s, d: s["state"] == 4, 5)
        time.sleep(0.5)
        R.figures["master_max_send_gap_ms"] = round(m.max_gap * 1e3, 1)
        m.sending(False)
        time.sleep(0.02)
        t_last = m.last_sent
        s = m.wait(lambda s, d: s["faults"] & (1 << MON_COMMAND), 2)
        node_log.flush()
        inval = [t for t in log_times(os.path.join(a.out, "emb-node.log"), "command invalid") if t > t_last]
        latched = [t for t in log_times(os.path.join(a.out, "emb-node.log"), "fault COMMAND latched") if t > t_last]
        inv_ms = (inval[0] - t_last) * 1e3 if inval else float("nan")
        lat_ms = (latched[0] - t_last) * 1e3 if latched else float("nan")
        st_ms = (s["t"] - t_last) * 1e3 if s else float("nan")
        R.figures.update({"command_invalid_after_ms": round(inv_ms, 1),
                          "command_fault_latched_after_ms": round(lat_ms, 1),
                          "command_fault_in_status_after_ms": round(st_ms, 1)})
        held = s is not None and abs(s["force_N"] - 15000) <= 400
        R.check("command_loss_deadline", inv_ms <= 32 and lat_ms <= 52 and st_ms <= 65 and held,
                f"last frame -> command invalid {inv_ms:.1f} ms (deadline 30), COMMAND latched {lat_ms:.1f} ms "
                f"(30 + 20 debounce), in BrakeStatus {st_ms:.1f} ms; force held at "
                f"{s['force_N'] if s else float('nan'):.0f} N (HOLD_COMMAND)")
        m.set(RESET)
        m.sending(True)
        m.wait(lambda s, d: s["state"] != 6, 3)
        m.set(APPLY, 20000)
        m.wait(lambda s, d: s["state"] == 4 and abs(s["force_N"] - 20000) < 400, 5)

        # Flood: random foreign frames and random frames on our own id, ~4000 frames/s in all
        # (500 kbit/s carries about 3,900 8-byte frames/s), for flood_s seconds.
        d0 = m.snapshot()[1]
        n_before = sum(1 for _ in open(os.path.join(a.out, "candump.log")))
        node.send_signal(signal.SIGUSR1)  # closes the timing window before the flood
        time.sleep(0.05)
        t_f = time.monotonic()
        gens = [subprocess.Popen(["cangen", a.iface, "-g", "0.4", "-I", "r", "-L", "r", "-D", "r"]),
                subprocess.Popen(["cangen", a.iface, "-g", "0.4", "-I", "100", "-L", "r", "-D", "r"])]
        time.sleep(a.flood_s / 2)
        m.set(APPLY, 10000)  # the genuine stream still commands the brake
        time.sleep(a.flood_s / 2)
        for g in gens:
            g.terminate()
        for g in gens:
            g.wait()
        t_e = time.monotonic()
        node.send_signal(signal.SIGUSR1)  # the flood's own timing window
        time.sleep(0.3)
        node_log.flush()
        win = [line for line in open(os.path.join(a.out, "emb-node.log")) if "timing window" in line]
        fw = {}
        if len(win) >= 2:
            import re
            g = re.search(r"(\d+) periods, lateness p50 (\d+) us, p99 (\d+) us, max (\d+) us, overruns (\d+)", win[-1])
            if g:
                fw = dict(zip(("periods", "p50", "p99", "max", "overruns"), map(int, g.groups())))
        s, d1 = m.snapshot()
        dump_f.flush()
        n_after = sum(1 for _ in open(os.path.join(a.out, "candump.log")))
        window = m.statuses_since(t_f)
        gaps = [b["t"] - a_["t"] for a_, b in zip(window, window[1:]) if b["t"] <= t_e]
        # The node's BrakeStatus gaps on the bus, from candump's kernel receive timestamps of the
        # flood's lines: the Python listener's own gaps (above, a figure) also hold its scheduling
        # on the one CPU under the flood (30.8 ms once, with the node's loop at 36 us max lateness).
        bus_t = []
        with open(os.path.join(a.out, "candump.log")) as dl:
            for i, line in enumerate(dl):
                if n_before <= i < n_after and f" {STATUS_ID:03X}#" in line:
                    try:
                        bus_t.append(float(line.split(")")[0].lstrip("(")))
                    except ValueError:
                        pass
        bus_gap = max((b - a_ for a_, b in zip(bus_t, bus_t[1:])), default=1e9)
        rate = (n_after - n_before) / (t_e - t_f)
        rejected = sum(d1.get(k, 0) - d0.get(k, 0) for k in DIAG[1] + ["rx_reserved"])
        alive = node.poll() is None
        R.figures.update({"flood_bus_frames_per_s": round(rate), "flood_status_max_gap_ms": round(max(gaps) * 1e3, 1),
                          "flood_status_max_bus_gap_ms": round(bus_gap * 1e3, 1),
                          "flood_jitter_p50_us": fw.get("p50"), "flood_jitter_p99_us": fw.get("p99"),
                          "flood_jitter_max_us": fw.get("max"), "flood_overruns": fw.get("overruns"),
                          "flood_periods": fw.get("periods")})
        # Deadlines kept: no period's work ran past the next deadline, and p99 lateness under a
        # tenth of the 1 ms period.
        ok = alive and s["state"] == 4 and abs(s["force_N"] - 10000) <= 400 and s["target_N"] == 10000 \
            and bus_gap <= 0.030 and fw.get("p99", 1e9) < 100 and fw.get("overruns", 1) == 0
        R.check("flood", ok,
                f"{rate:.0f} frames/s on the bus for {t_e - t_f:.1f} s; node alive {alive}; rejected on our id "
                f"(saturating 8-bit counters) {rejected}; target moved to {s['target_N']} N by the genuine stream, "
                f"force {s['force_N']} N; longest BrakeStatus gap on the bus {bus_gap * 1e3:.1f} ms "
                f"({len(bus_t)} frames; "
                f"{max(gaps) * 1e3:.1f} ms at the Python listener); loop lateness during the "
                f"flood ({fw.get('periods')} periods) p50 {fw.get('p50')} us p99 {fw.get('p99')} us "
                f"max {fw.get('max')} us, "
                f"overruns {fw.get('overruns')}")

        # Issue 12 items 5 and 14, with SecOC on: a replayed recorded frame whose E2E counter is the
        # one due, a second master without the key, and a duplicate stream 2..14 periods late.
        for kind, counter, check in (("replay", "rx_freshness", "secoc_replay"),
                                     ("masquerade", "rx_auth", "secoc_masquerade")):
            before, after, targets, states = m.inject_and_watch(kind, counter)
            R.check(check, after - before >= 1 and targets == {10000} and states == {"FORCE_TRACKING"},
                    f"{counter} {before} -> {after}; targets seen {sorted(targets)}; states {sorted(states)}")
        d0 = m.snapshot()[1]
        t_d = time.monotonic()
        m.delayed_stream(True)
        time.sleep(2.0)
        m.delayed_stream(False)
        time.sleep(0.2)
        d1 = m.snapshot()[1]
        window = m.statuses_since(t_d)
        rejected = sum(d1.get(k, 0) - d0.get(k, 0) for k in ("rx_freshness", "rx_repeated", "rx_sequence", "rx_stale"))
        ok = window and {x["state"] for x in window} == {4} and {x["target_N"] for x in window} == {10000} \
            and all(x["faults"] == 0 for x in window) and rejected >= 20
        R.check("secoc_delayed_stream", ok,
                "2 s of every frame repeated 2..14 periods late: "
                f"states {sorted({ST_NAMES[x['state']] for x in window})}, "
                f"targets {sorted({x['target_N'] for x in window})}, faults {sorted({x['faults'] for x in window})}; "
                f"rejected (8-bit, saturating) +{rejected}")

        t_sig = time.monotonic()
        node.send_signal(signal.SIGINT)
        try:
            rc = node.wait(timeout=10)
        except subprocess.TimeoutExpired:
            rc = None
        node_log.flush()
        text = open(os.path.join(a.out, "emb-node.log")).read()
        tail = text[text.rfind("stop requested"):] if "stop requested" in text else ""
        ok = rc == 0 and "-> GAP_RECOVERY" in tail and "GAP_RECOVERY -> RELEASED" in tail
        R.check("sigint_release", ok, f"exit {rc} {time.monotonic() - t_sig:.2f} s after SIGINT; "
                f"log after the request shows GAP_RECOVERY then RELEASED: {ok}")

        # Issue 12 item 12: SIGINT while in FAULT (HOLD_COMMAND at 15 kN) exited at once, clamped.
        node_log.close()
        node, node_log = run_node(a.node, ["--iface", a.iface, "--controller", "pid", "--rt-priority", "50"]
                                  + pin + secoc, a.out + "/fault-stop")
        m.set(CALIBRATE)
        m.sending(True)
        s = m.wait(lambda s, d: s["state"] == 2, 90)
        m.set(APPLY, 15000)
        m.wait(lambda s, d: s["state"] == 4, 5)
        time.sleep(0.5)
        m.sending(False)
        s = m.wait(lambda s, d: s["state"] == 6 and s["faults"] & (1 << MON_COMMAND), 2)
        clamped = s["force_N"] if s else float("nan")
        t_sig = time.monotonic()
        node.send_signal(signal.SIGINT)
        try:
            rc = node.wait(timeout=120)  # bounded by the host's timeout too
        except subprocess.TimeoutExpired:
            rc = None
        node_log.flush()
        text = open(os.path.join(a.out, "fault-stop", "emb-node.log")).read()
        s2 = m.snapshot()[0] or {}
        ok = s is not None and clamped > 14000 and rc == 0 and "released to the release position in FAULT" in text \
            and abs(s2.get("clearance_mm", 0.0) - 1.0) <= 0.03 and s2.get("force_N", 1e9) <= 100
        R.figures.update({"fault_stop_clamped_N": clamped, "fault_stop_clearance_mm": s2.get("clearance_mm")})
        R.check("sigint_in_fault", ok, f"FAULT (COMMAND) holding {clamped:.0f} N; SIGINT -> exit {rc} after "
                f"{time.monotonic() - t_sig:.2f} s; last status: state {s2.get('state')}, force {s2.get('force_N')} N, "
                f"clearance {s2.get('clearance_mm')} mm; log says released in FAULT: "
                f"{'released to the release position in FAULT' in text}")
    except Exception as e:  # a crash of the driver is a failed run, with what already ran kept
        import traceback
        traceback.print_exc()
        print(f"can-vm-test: driver error: {e!r}", flush=True)
    finally:
        m.close()
        if node.poll() is None:
            node.kill()
        dump.terminate()
        dump.wait()
        dump_f.close()
        node_log.close()

    missing = [c for c in CHECKS if c not in {x["check"] for x in R.checks}]
    for c in missing:
        R.check(c, False, "did not run")
    json.dump({"checks": R.checks, "figures": R.figures}, open(os.path.join(a.out, "vm_checks.json"), "w"), indent=1)
    for name in os.listdir(a.out):
        src = os.path.join(a.out, name)
        if os.path.isdir(src):
            shutil.copytree(src, os.path.join(final_out, name), dirs_exist_ok=True)
        else:
            shutil.copy(src, final_out)
    failed = [x["check"] for x in R.checks if not x["passed"]]
    print(f"can-vm-test: {len(R.checks) - len(failed)}/{len(R.checks)} checks passed; figures {json.dumps(R.figures)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
