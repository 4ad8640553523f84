"""The split exchange on CAN FD, sans-IO: DriveHorizon and DriveHorizonFeedback as frames.

A classic CAN frame carries 8 bytes and one horizon element needs 20, so the split profile
runs on CAN FD (64 data bytes, CiA 1301 PDOs) at the node's RPDO2–4 and TPDO2–3 COB-IDs;
``arcdrive.dbc`` declares every signal. Master → drive, each exchange, then SYNC:

    HZ_GAINS     0x500 + node  part 0, 1: HorizonGains as f64 (eq. 12, 38), when they change
                               and with every horizon sent whole
    HZ_HEAD      0x300 + node  seq, controlword, sync, ack, start (as DriveHorizon), then count,
                               fresh and tail: which of the count elements follow, basis:
                               the SYNC of the horizon last sent whole (below), and layout
    HZ_ELEMENTS  0x400 + node  offset from sync, n ≤ 3, then n elements: y_d i32 in steps
                               of 5 nm; ẏ_d, u_a, h, g f32

Drive → master, the answer of each SYNC the master sent:

    FB_HEAD      0x280 + node  seq, statusword, position, sync, held, start, faults (as
                               DriveHorizonFeedback), then n, the SYNC of the first sample,
                               and layout
    FB_SAMPLES   0x380 + node  index of its first sample, n ≤ 4, then n samples: SYNC − first
                               u16, position i32, y_d i32 in steps of 5 nm, u i32 µV, flags u8

Each kind of frame has one length, the next CAN FD length above its layout (a frame with
fewer elements or samples than it holds is padded). The f32 fields round ẏ_d, u_a, h and g
to 24 bits (a relative 6e-8), y_d goes in whole steps of ``Y_STEP_M`` = 5 nm (an int32 holds
±10.7 m, the protocol's ±10 m of stroke; the position it is compared with has counts of 1 µm),
and the answer's other fields keep the codec's precision: three elements fill a frame, four
samples nearly. The y_d of an answer is read back as the master sent it for that SYNC
(``HorizonSender.exact_y``): the master tells by equality which element the drive ran.
Each head carries ``LAYOUT``, the number of this layout (also the major of the EDS's revision
number): a head of another layout is refused (``malformed``), so a peer of another protocol
version never has its frames read as this one's.

**The delta.** A horizon holds 250 elements, 5 kB. Sent whole every 16 SYNCs that would be
780 kB/s (6.3 Mbit/s), more than a CAN FD bus carries with a 5 Mbit/s data phase. So a
horizon of ``count`` SYNCs from ``sync`` travels as its first ``fresh`` elements, which carry
the newest θ̂, and the elements from ``tail`` on, which the drive was not sent before
(``HorizonSender``). The drive's ``HorizonReceiver`` keeps every element it was sent, by
SYNC, and fills the SYNCs between from them, so the drive loads the whole horizon as over
zenoh, with an older θ̂ in its middle (which only a silence of the master reaches). A
horizon goes whole when the master says it is new (``HorizonFrame.keep_from`` = 0: a new
reference), for a new drive or one that answers without the split (``whole_next``, set by the
link), and when the drive answers that it holds fewer elements than it was sent, by more than
``HELD_SLACK`` (it lost frames, or restarted). The drive fills only from the elements of the
horizon sent whole at ``basis`` and after: a drive that missed it (a lost frame) takes no
horizon until the next whole one, and goes on with the one it holds. At an exchange every 8
periods that is 48 elements per 16 SYNCs (16 fresh in each of two horizons, 16 new far
ones, each run of 16 in 6 frames): 18 element frames, 2 heads, 2 SYNCs and 6 answer frames
(a head and 2 of samples per exchange) per 6.4 ms, 4,375 frames/s, 3,437 of them the
master's.

A receiver takes a message once all its frames are in; a head that comes before the last
message's frames are complete drops that message, counted ``incomplete``. Frames that do not
decode are counted ``malformed`` and change nothing, and so is a frame of a message that
came before for the same head (CAN delivers a frame twice when its sender retransmits after
an error in the last bit of its end of frame). Every value is checked as the codec checks it
(``fields``' ranges, the messages' cross-field checks).
"""
from __future__ import annotations

import struct
from collections import deque
from collections.abc import Iterable

from arcdrive.protocol.can.frames import cob_id
from arcdrive.protocol.can.horizon import HORIZON_MIN, Element, HorizonFrame
from arcdrive.protocol.checks import DECODING
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.fastpath import RealItemsArray
from arcdrive.protocol.errors import DecodeError, EncodeError, InconsistentFields, WrongLength
from arcdrive.protocol.fields import Record
from arcdrive.protocol.messages.horizon import (
    BACKFILL_MAX, DriveHorizon, DriveHorizonFeedback, DriveSample, HorizonGains)
from arcdrive.protocol.payloads import CODECS

HZ_HEAD_BASE = 0x300       # RPDO2 + node
HZ_ELEMENTS_BASE = 0x400   # RPDO3 + node
HZ_GAINS_BASE = 0x500      # RPDO4 + node
FB_HEAD_BASE = 0x280       # TPDO2 + node
FB_SAMPLES_BASE = 0x380    # TPDO3 + node
LAYOUT = 3                 # this frame layout, in each head and as the major of the EDS's
                           # revision number (0x1018 sub3). 3: the answer carries start;
                           # 2: y_d in 5 nm steps; 1: y_d as f64
HELD_SLACK = 32            # elements: a drive holding this many fewer than sent gets a whole one
SENT_KEPT = 256            # horizons whose end an answer is held against (a late one's too)
Y_KEPT = 4096              # SYNCs back whose y_d as sent an answer's y_d is read as (1.6 s)

HZ_HEAD = struct.Struct("<HHQQQHHHQB")   # seq, controlword, sync, ack, start, count, fresh,
                                         # tail, basis, layout
HZ_ELEMENTS = struct.Struct("<HBx")      # offset of the first element from sync, n
ELEMENT = struct.Struct("<iffff")        # y_d in Y_STEP_M, ẏ_d, u_a, h, g
ELEMENTS_PER_FRAME = 3
Y_STEP_M = 5e-9                          # y_d on the bus: whole steps of this
HZ_GAINS = struct.Struct("<B7x7d")       # part, then 7 gains (part 1: 6 and a 0.0)
FB_HEAD = struct.Struct("<HHiQHQIBQB")   # seq, statusword, position, sync, held, start,
                                         # faults, n, first, layout
FB_SAMPLES = struct.Struct("<BB")        # index of the first sample, n
SAMPLE = struct.Struct("<HiiiB")         # SYNC − first, position, y_d in Y_STEP_M, u µV, flags
SAMPLES_PER_FRAME = 4
ELEMENTS_FRAME = HZ_ELEMENTS.size + ELEMENTS_PER_FRAME * ELEMENT.size
SAMPLES_FRAME = FB_SAMPLES.size + SAMPLES_PER_FRAME * SAMPLE.size
WHOLE_FRAMES = 2 + 1 + -(-HORIZON_MIN // ELEMENTS_PER_FRAME)   # a horizon sent whole: gains,
                                                               # head, elements
FD_LENGTHS = (0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64)

_GAIN_NAMES = tuple(f.name for f in Record.of(HorizonGains).fields)
_HORIZON = Record.of(DriveHorizon)                 # its head, the gains among it
_HORIZON_SHAPE = CODECS[MessageType.DRIVE_HORIZON]
assert isinstance(_HORIZON_SHAPE, RealItemsArray)
_items_ok = _HORIZON_SHAPE.items_ok                # the codec's own element checks
_horizon_check = _HORIZON_SHAPE.record.check
_ANSWER = Record.of(DriveHorizonFeedback)
_ANSWER_CHECK = CODECS[MessageType.DRIVE_HORIZON_FEEDBACK].record.check
_SAMPLE = Record.of(DriveSample)


def fd_length(n: int) -> int:
    """The shortest CAN FD data length that holds ``n`` bytes."""
    for length in FD_LENGTHS:
        if length >= n:
            return length
    raise EncodeError(f"{n} bytes do not fit one CAN FD frame (at most 64)")


def _pad(data: bytes, size: int = 0) -> bytes:
    return data + bytes(fd_length(max(len(data), size)) - len(data))


def _need(data: bytes | bytearray | memoryview, size: int, what: str) -> None:
    if len(data) < size:
        raise WrongLength(f"{what} frame has {len(data)} data bytes; at least {size} are needed")


def _part(data: bytes | bytearray, layout: struct.Struct, item: struct.Struct, what: str,
          head: tuple | None) -> tuple[int, int]:
    """(first, n) of a frame that carries n items after ``layout``: long enough for them, and
    after the head frame of its message (``head``)."""
    _need(data, layout.size, what)
    first, n = layout.unpack_from(data)
    _need(data, layout.size + n * item.size, what)
    if head is None:
        raise DecodeError(f"{what} without its {what.split('_')[0]}_HEAD")
    return first, n


def _layout(layout: int, what: str, reader: str) -> None:
    if layout != LAYOUT:
        raise InconsistentFields(f"{what} of frame layout {layout}; this {reader} reads layout "
                                 f"{LAYOUT} only: the peer runs another arcdrive protocol "
                                 "version")


class Ids:
    """The COB-IDs of one node's split profile."""

    def __init__(self, node: int) -> None:
        self.hz_head, self.hz_elements, self.hz_gains = (
            cob_id(b, node) for b in (HZ_HEAD_BASE, HZ_ELEMENTS_BASE, HZ_GAINS_BASE))
        self.fb_head, self.fb_samples = cob_id(FB_HEAD_BASE, node), cob_id(FB_SAMPLES_BASE, node)


# ---- master → drive ---------------------------------------------------------------------------

def gains_frames(gains: HorizonGains) -> list[bytes]:
    values = [float(getattr(gains, name)) for name in _GAIN_NAMES]
    values += [0.0] * (14 - len(values))
    try:
        return [HZ_GAINS.pack(part, *values[7 * part:7 * part + 7]) for part in (0, 1)]
    except struct.error as err:
        raise EncodeError(f"HorizonGains cannot go in HZ_GAINS: {err}") from None


def element_frames(flat: list[float], offsets: Iterable[tuple[int, int]]) -> list[bytes]:
    """The HZ_ELEMENTS frames of the elements [a, b) for each (a, b), from the wire's flat rows."""
    out = []
    pack = ELEMENT.pack
    for a, b in offsets:
        for i in range(a, b, ELEMENTS_PER_FRAME):
            n = min(ELEMENTS_PER_FRAME, b - i)
            out.append(_pad(HZ_ELEMENTS.pack(i, n) + b"".join(
                pack(round(flat[5 * j] / Y_STEP_M), *flat[5 * j + 1:5 * j + 5])
                for j in range(i, i + n)), ELEMENTS_FRAME))
    return out


class HorizonSender:
    """The master's side: which elements of each horizon go on the bus (see above)."""

    def __init__(self) -> None:
        self._basis = 0                       # the SYNC of the horizon last sent whole
        self._gains: HorizonGains | None = None
        self.whole_next = True                # set by the link when the drive holds too few
        self.whole = 0                        # horizons sent whole
        # (SYNC, one past the last SYNC the drive was sent) of each horizon, the newest last
        self._sent: deque[tuple[int, int]] = deque(maxlen=SENT_KEPT)
        self._y: dict[int, tuple[float, ...]] = {}   # SYNC: every y_d sent for it, exactly
        self._y_pruned = 0

    def frames(self, frame: HorizonFrame) -> tuple[list[bytes], bytes, list[bytes]]:
        """(HZ_GAINS frames, the HZ_HEAD frame, the HZ_ELEMENTS frames) of ``frame``."""
        head, flat = frame.head, frame.flat
        count, rest = divmod(len(flat), 5)
        if rest or not 1 <= count <= 0xFFFF:
            raise EncodeError(f"a horizon of {len(flat)} values is not whole elements of 5")
        if not _items_ok(flat):
            from arcdrive.protocol import codec  # the generic path names the bad field
            codec.encode_frame(frame)
            raise EncodeError("a horizon element is outside its range")
        n = head.sync
        keep = frame.keep_from
        end = self._sent[-1][1] if self._sent else None
        whole = (keep <= 0 or self.whole_next or end is None or end < n + keep
                 or end > n + count + 0xFFFF)
        if whole:
            fresh = tail = count
            end, basis = n + count, n
        else:
            assert end is not None
            fresh = min(keep, count)
            tail = min(max(fresh, end - n), count)
            end, basis = max(end, n + count), self._basis
        send_gains = whole or head.gains != self._gains
        # every frame is made before the sender records it as sent: a refused horizon (a
        # field beyond its frame) leaves the next one to go as if it had never been
        gains = gains_frames(head.gains) if send_gains else []
        try:
            hz = _pad(HZ_HEAD.pack(head.seq, head.controlword, head.sync, head.ack, head.start,
                                   count, fresh, tail, basis, LAYOUT))
        except struct.error as err:
            raise EncodeError(f"DriveHorizon cannot go in HZ_HEAD: {err}") from None
        elements = element_frames(flat, [(0, fresh), (tail, count)])
        if whole:
            self._basis, self.whole_next = n, False
            self.whole += 1
        if send_gains:
            self._gains = head.gains
        self._sent.append((n, end))
        self._keep_y(n, flat, ((0, fresh), (tail, count)))
        return gains, hz, elements

    def _keep_y(self, n: int, flat: list[float], runs) -> None:
        ys = self._y
        for a, b in runs:
            for j in range(a, b):
                y, was = flat[5 * j], ys.get(n + j)
                if was is None:
                    ys[n + j] = (y,)
                elif y not in was:
                    ys[n + j] = was + (y,)
        if n - self._y_pruned >= Y_KEPT:
            self._y = {k: v for k, v in ys.items() if k >= n - Y_KEPT}
            self._y_pruned = n

    def exact_y(self, sync: int, steps: int) -> float:
        """An answer's y_d, ``steps`` of ``Y_STEP_M`` at SYNC ``sync``, as the master sent it
        for that SYNC (the master tells by equality which element the drive ran), the newest
        of two in one step (what the drive holds unless it lost a frame: a new trajectory
        leaving the old one's y_d by less than a step); a y_d it did not send (the drive's
        own stop) or sent too long ago stays on the grid."""
        for y in reversed(self._y.get(sync, ())):
            if round(y / Y_STEP_M) == steps:
                return y
        return steps * Y_STEP_M

    def answered(self, sync: int, held: int) -> None:
        """The drive's answer of SYNC ``sync`` says it holds ``held`` elements after it.

        It is held against what the drive had been sent by SYNC ``sync`` (the horizons with a
        SYNC up to it), not against what was sent since: an answer read late, behind newer
        horizons, is not a drive that lost frames."""
        sent = self._sent
        while len(sent) > 1 and sent[1][0] <= sync:
            sent.popleft()
        if sent and sent[0][0] <= sync and held + HELD_SLACK < sent[0][1] - sync - 1:
            self.whole_next = True


class _Refusals:
    """``malformed`` counts the frames refused, ``refused`` says why the last one was."""

    malformed = 0
    refused: str | None = None

    def _refuse(self, err: Exception) -> None:
        self.malformed += 1
        self.refused = str(err) or type(err).__name__


class HorizonReceiver(_Refusals):
    """The drive's side: the horizons the master sent, each whole once its frames are in."""

    def __init__(self) -> None:
        self._parts: list[tuple[float, ...] | None] = [None, None]
        self.gains: HorizonGains | None = None
        self._head: tuple | None = None       # the HZ_HEAD values of the horizon coming in
        self._missing = 0                     # its element frames' elements not in yet
        self._got: set[int] = set()           # the offsets of those in (a frame seen twice)
        self._kept: dict[int, Element] = {}   # every element sent, by SYNC
        self._basis: int | None = None        # the SYNC of the last horizon taken whole
        self._ready: tuple[DriveHorizon, list[Element]] | None = None
        self.malformed = self.incomplete = self.unfilled = 0

    def on_gains(self, data: bytes | bytearray) -> None:
        try:
            _need(data, HZ_GAINS.size, "HZ_GAINS")
            part, *values = HZ_GAINS.unpack_from(data)
            if part not in (0, 1):
                raise DecodeError(f"HZ_GAINS part {part}; 0 or 1 is accepted")
        except (DecodeError, struct.error) as err:
            self._refuse(err)
            return
        self._parts[part] = tuple(values)

    def on_head(self, data: bytes | bytearray) -> None:
        if self._head is not None and self._missing:
            self.incomplete += 1
        self._head, self._ready = None, None
        try:
            _need(data, HZ_HEAD.size, "HZ_HEAD")
            *fields, layout = HZ_HEAD.unpack_from(data)
            _layout(layout, "HZ_HEAD", "drive")
            values = tuple(fields)
            seq, cw, sync, ack, start, count, fresh, tail, basis = values
            if not (1 <= count and 0 <= fresh <= tail <= count):
                raise InconsistentFields(f"HZ_HEAD count {count}, fresh {fresh}, tail {tail}; "
                                         "0 <= fresh <= tail <= count, count >= 1 is accepted")
            if basis == sync and fresh != count:
                raise InconsistentFields(f"HZ_HEAD sent whole (basis = sync = {sync}) with fresh "
                                         f"{fresh} of count {count}; a whole horizon sends every "
                                         "element")
        except (DecodeError, struct.error) as err:
            self._refuse(err)
            return
        if basis == sync:                     # whole: what was kept is another reference's
            self._kept.clear()
            self._basis = sync
        elif basis != self._basis:            # built on a whole horizon this drive missed
            self.unfilled += 1
            return
        else:
            for s in [s for s in self._kept if s < sync]:
                del self._kept[s]
        self._head, self._missing, self._got = values, fresh + count - tail, set()
        self._complete()

    def on_elements(self, data: bytes | bytearray) -> None:
        head = self._head
        try:
            offset, n = _part(data, HZ_ELEMENTS, ELEMENT, "HZ_ELEMENTS", head)
            assert head is not None
            sync, count, fresh, tail = head[2], head[5], head[6], head[7]
            if not (1 <= n <= ELEMENTS_PER_FRAME and (offset + n <= fresh
                                                      or tail <= offset <= count - n)):
                raise InconsistentFields(f"HZ_ELEMENTS {offset}+{n} is not among the elements "
                                         f"HZ_HEAD announced ([0, {fresh}) and [{tail}, {count}))")
            if not self._got.isdisjoint(range(offset, offset + n)):
                raise InconsistentFields(f"HZ_ELEMENTS {offset}+{n} came before for this HZ_HEAD "
                                         "(a frame received twice)")
            end = HZ_ELEMENTS.size + n * ELEMENT.size
            flat = [x for y, *rest in ELEMENT.iter_unpack(bytes(data[HZ_ELEMENTS.size:end]))
                    for x in (y * Y_STEP_M, *rest)]
            if not _items_ok(flat):
                raise DecodeError("an HZ_ELEMENTS element is outside its range or not finite")
        except (DecodeError, struct.error) as err:
            self._refuse(err)
            return
        for k in range(n):
            self._kept[sync + offset + k] = Element(*flat[5 * k:5 * k + 5])
        self._got.update(range(offset, offset + n))
        self._missing -= n
        self._complete()

    def _complete(self) -> None:
        if self._head is None or self._missing > 0 or self._ready is not None:
            return
        seq, cw, sync, ack, start, count, fresh, tail, basis = self._head
        gains = self._gains()
        if gains is None:
            self.incomplete += 1
            self._head = None
            return
        elements = []
        for j in range(sync, sync + count):
            e = self._kept.get(j)
            if e is None:                     # the master sent what the drive lacks: load the
                self.unfilled += 1            # SYNCs up to it; a low ``held`` asks for all
                break
            elements.append(e)
        it = iter((seq, cw, sync, ack, start, *(getattr(gains, k) for k in _GAIN_NAMES)))
        try:
            msg = DriveHorizon(**{f.name: f.take(it, DECODING) for f in _HORIZON.fields},
                               elements=())
            if _horizon_check is not None:
                _horizon_check(msg, DECODING)
        except DecodeError as err:
            self._refuse(err)
            self._head = None
            return
        self._ready = (msg, elements)

    def _gains(self) -> HorizonGains | None:
        a, b = self._parts
        if a is None or b is None:
            return self.gains
        values = (a + b)[:len(_GAIN_NAMES)]
        try:
            self.gains = _HORIZON.fields[-1].record.take(iter(values), DECODING)
        except DecodeError as err:
            self._refuse(err)
        self._parts = [None, None]
        return self.gains

    def take(self) -> tuple[DriveHorizon, list[Element]] | None:
        """At SYNC: the horizon whose frames are all in (once), or None."""
        ready, self._ready = self._ready, None
        if ready is not None:
            self._head = None
        return ready


# ---- drive → master ---------------------------------------------------------------------------

def answer_frames(fb: DriveHorizonFeedback) -> list[bytes]:
    """FB_HEAD and the FB_SAMPLES frames of ``fb``; samples whose SYNC is more than 65,535
    after the first are left for the next answer (the master has not acknowledged them)."""
    samples = fb.samples
    first = samples[0].sync if samples else 0
    samples = tuple(s for s in samples if s.sync - first <= 0xFFFF)
    try:
        out = [_pad(FB_HEAD.pack(fb.seq, fb.statusword, fb.position_counts, fb.sync, fb.held,
                                 fb.start, int(fb.faults), len(samples), first, LAYOUT))]
        for i in range(0, len(samples), SAMPLES_PER_FRAME):
            part = samples[i:i + SAMPLES_PER_FRAME]
            out.append(_pad(FB_SAMPLES.pack(i, len(part)) + b"".join(
                SAMPLE.pack(s.sync - first, s.position_counts, round(s.y_d_m / Y_STEP_M),
                            round(s.u_v * 1e6), int(s.flags)) for s in part), SAMPLES_FRAME))
    except (struct.error, ValueError, OverflowError) as err:     # round(NaN), round(inf)
        raise EncodeError(f"DriveHorizonFeedback cannot go in FB frames: {err}") from None
    return out


class AnswerReceiver(_Refusals):
    """The master's side: each DriveHorizonFeedback once its frames are in; ``exact_y``
    (``HorizonSender.exact_y``) gives each sample's y_d back as the master sent it."""

    def __init__(self, exact_y=None) -> None:
        self._y = exact_y or (lambda sync, steps: steps * Y_STEP_M)
        self._head: tuple | None = None
        self._samples: list[DriveSample | None] = []
        self._missing = 0
        self.malformed = self.incomplete = 0

    def on_head(self, data: bytes | bytearray) -> DriveHorizonFeedback | None:
        if self._head is not None and self._missing:
            self.incomplete += 1
        self._head = None
        try:
            _need(data, FB_HEAD.size, f"FB_HEAD (layout {LAYOUT})")   # layout 2's had 32
            *fields, layout = FB_HEAD.unpack_from(data)
            _layout(layout, "FB_HEAD", "master")
            values = tuple(fields)
            if values[7] > BACKFILL_MAX:
                raise InconsistentFields(f"FB_HEAD announces {values[7]} samples; at most "
                                         f"{BACKFILL_MAX} are accepted")
        except (DecodeError, struct.error) as err:
            self._refuse(err)
            return None
        self._head, self._missing = values, values[7]
        self._samples = [None] * values[7]
        return self._complete()

    def on_samples(self, data: bytes | bytearray) -> DriveHorizonFeedback | None:
        head = self._head
        try:
            index, n = _part(data, FB_SAMPLES, SAMPLE, "FB_SAMPLES", head)
            assert head is not None
            if not (1 <= n <= SAMPLES_PER_FRAME and index + n <= len(self._samples)) \
                    or any(s is not None for s in self._samples[index:index + n]):
                raise InconsistentFields(f"FB_SAMPLES {index}+{n} is not among the "
                                         f"{len(self._samples)} samples FB_HEAD announced")
            first, y_of = head[8], self._y
            taken = []
            for k in range(n):
                d, pos, y_d, u, flags = SAMPLE.unpack_from(data, FB_SAMPLES.size + k * SAMPLE.size)
                it = iter((first + d, pos, y_of(first + d, y_d), u, flags))
                taken.append(DriveSample(**{f.name: f.take(it, DECODING) for f in _SAMPLE.fields}))
        except (DecodeError, struct.error) as err:
            self._refuse(err)
            return None
        self._samples[index:index + n] = taken
        self._missing -= n
        return self._complete()

    def _complete(self) -> DriveHorizonFeedback | None:
        if self._head is None or self._missing > 0:
            return None
        *fields, _, _ = self._head            # n and first: the samples have them
        self._head = None
        it = iter(fields)
        try:
            fb = DriveHorizonFeedback(**{f.name: f.take(it, DECODING) for f in _ANSWER.fields},
                                      samples=tuple(self._samples))   # type: ignore[arg-type]
            check = _ANSWER_CHECK
            if check is not None:
                check(fb, DECODING)
        except DecodeError as err:
            self._refuse(err)
            return None
        return fb
