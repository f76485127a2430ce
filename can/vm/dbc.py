"""spec/emb.dbc read at run time: the VM checks encode and decode frames by the DBC's signal
positions and scales, never by positions written out in Python (issue 13 item 4). Only what the DBC
of this project uses: Intel byte order, unsigned raw values, one multiplexer per message."""
import os
import re

DBC_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "spec", "emb.dbc")
_BO = re.compile(r"BO_ (\d+) (\w+): (\d+) ")
_SG = re.compile(r"\s*SG_ (\w+)(?: (M|m\d+))? : (\d+)\|(\d+)@1\+ \(([-+\d.eE]+),([-+\d.eE]+)\) "
                 r"\[([-+\d.eE]+)\|([-+\d.eE]+)\] \"([^\"]*)\"")


class Signal:
    def __init__(self, name, mux, start, length, scale, offset, lo, hi, unit):
        self.name, self.start, self.length = name, start, length
        self.scale, self.offset, self.lo, self.hi, self.unit = scale, offset, lo, hi, unit
        # None: always present; "M": the multiplexer; an int: present on that page only
        self.mux = None if mux is None else ("M" if mux == "M" else int(mux[1:]))

    def get(self, data):
        raw = (int.from_bytes(bytes(data), "little") >> self.start) & ((1 << self.length) - 1)
        value = raw * self.scale + self.offset
        return int(round(value)) if float(self.scale).is_integer() and float(self.offset).is_integer() else value

    def raw(self, value):
        r = int(round((value - self.offset) / self.scale))
        if not 0 <= r < (1 << self.length):
            raise ValueError(f"{self.name}: {value} does not fit {self.length} bits")
        return r

    def put(self, data, value):
        """Writes `value` into the bytearray `data` (8 bytes) at the signal's bits."""
        word = int.from_bytes(bytes(data), "little")
        mask = ((1 << self.length) - 1) << self.start
        word = (word & ~mask) | (self.raw(value) << self.start)
        data[:] = word.to_bytes(len(data), "little")


class Message:
    def __init__(self, name, can_id, dlc):
        self.name, self.id, self.dlc, self.signals = name, can_id, dlc, {}

    def __getitem__(self, signal):
        return self.signals[signal]

    def page(self, page):
        """The signals present on one page of a multiplexed message (not the multiplexer)."""
        return [s for s in self.signals.values() if s.mux == page]


def load(path=DBC_PATH, wheel="FL"):
    """{base name: Message} for the frames of one wheel ("BrakeStatus" for BrakeStatus_FL)."""
    messages, current = {}, None
    with open(path) as f:
        for line in f:
            m = _BO.match(line)
            if m:
                base, _, w = m.group(2).rpartition("_")
                current = None
                if w == wheel:
                    current = messages[base] = Message(base, int(m.group(1)), int(m.group(3)))
                continue
            s = _SG.match(line)
            if s and current is not None:
                name, mux, start, length, scale, offset, lo, hi, unit = s.groups()
                current.signals[name] = Signal(name, mux, int(start), int(length), float(scale), float(offset),
                                               float(lo), float(hi), unit)
    if not messages:
        raise SystemExit(f"dbc.py: no messages of wheel {wheel} in {path}")
    return messages


def snake(name):
    """DBC signal name to the checks' key: RxCrc -> rx_crc, JitterP50 -> jitter_p50, E2eState -> e2e_state."""
    return re.sub(r"(?<=[a-z0-9])([A-Z])", r"_\1", name).lower()
