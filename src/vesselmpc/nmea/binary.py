"""IEC 61162-1 ``BBM`` and ``ABM``: a controller asks its AIS transponder to send binary data.

A station on a ship's network does not transmit AIS itself: it hands the binary data of
a message to its transponder, which adds the AIS header (message ID, repeat indicator,
its own MMSI; addressed also the sequence number, destination and retransmit flag) and
transmits it in its slots. pynmea2 has no class for these sentences: they are built here
with the project's checksum (:mod:`vesselmpc.nmea.framing`) and read with the same.

``!VMBBM,n,i,s,c,m,data,f*hh`` (broadcast binary message): 1 total sentences (1-9),
2 sentence number (1-9), 3 sequential message identifier (0-9), 4 AIS channel (0 no
preference, 1 A, 2 B, 3 both), 5 ITU-R M.1371 message ID (8), 6 encapsulated data
(six-bit armour), 7 fill bits (0-5; 0 but in the last sentence).

``!VMABM,n,i,s,mmsi,c,m,data,f*hh`` (addressed binary message): 1 total sentences,
2 sentence number, 3 sequential message identifier (0-3, the message's sequence
number), 4 destination MMSI, 5 AIS channel, 6 message ID (6), 7 data, 8 fill bits.

The encapsulated data is the message's binary data from its application identifier
on (:func:`vesselmpc.ais.route_info.binary_data_bits`). docs/live.md has the fields.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from vesselmpc.ais.route_info import (
    RouteIntent,
    RouteMessageError,
    armour,
    binary_data_bits,
    header_bits,
    message_sentences,
)
from vesselmpc.nmea.framing import MAX_SENTENCE, TALKER, checksum

BINARY_BITS = {"BBM": 952, "ABM": 920}
"""Most binary data bits (with the application identifier) of message 8 (broadcast)
and message 6 (addressed), five slots (ITU-R M.1371)."""
CHANNEL_BOTH = 3
"""Field 'AIS channel': 3 both channels (0 no preference, 1 A, 2 B)."""
MAX_PENDING = 16
"""Multi-sentence messages assembled at a time (a new one drops the oldest)."""
_SENTENCE = re.compile(r"^!([A-Z0-9]{2})(BBM|ABM),([^*]*)\*([0-9A-Fa-f]{2})$")
_FIELDS = {"BBM": 7, "ABM": 8}


@dataclass(frozen=True)
class BinaryMessage:
    """The binary data of one BBM or ABM message (all its sentences).

    Attributes:
        kind: ``"BBM"`` or ``"ABM"``.
        message_id: ITU-R M.1371 message ID (8 broadcast, 6 addressed).
        bits: the binary data (``"0"``/``"1"``).
        sequence: sequential message identifier.
        channel: AIS channel field (0-3).
        destination: the addressee's MMSI (ABM), None for BBM.
        sentences: how many sentences carried it.
    """

    kind: str
    message_id: int
    bits: str
    sequence: int
    channel: int
    destination: int | None
    sentences: int


def _unarmour(payload: str, fill: int) -> str:
    out = []
    for char in payload:
        value = ord(char) - 48
        if value > 40:
            value -= 8
        if not (0 <= value < 64 and ("0" <= char <= "W" or "`" <= char <= "w")):
            raise ValueError(f"not six-bit armour: {char!r}")
        out.append(format(value, "06b"))
    bits = "".join(out)
    return bits[:len(bits) - fill] if fill else bits


def binary_sentences(kind: str, message_id: int, bits: str, sequence: int,
                     destination: int | None = None, channel: int = CHANNEL_BOTH,
                     talker: str = TALKER) -> list[str]:
    """The ``BBM`` (``destination`` None) or ``ABM`` sentences of binary data ``bits``
    (as many as the 82-character limit needs)."""
    if len(bits) > BINARY_BITS[kind]:
        raise RouteMessageError(f"{len(bits)} bits of binary data: message {message_id} "
                                f"holds {BINARY_BITS[kind]}")
    payload, fill = armour(bits)
    head = [str(sequence), str(channel), str(message_id)] if kind == "BBM" else \
        [str(sequence), str(destination), str(channel), str(message_id)]
    room = MAX_SENTENCE - len(f"!{talker}{kind},9,9,{','.join(head)},,5*hh")
    chunks = [payload[i:i + room] for i in range(0, max(len(payload), 1), room)]
    if len(chunks) > 9:
        raise RouteMessageError(f"binary data of {len(bits)} bits needs more than 9 sentences")
    out = []
    for i, chunk in enumerate(chunks):
        last = i == len(chunks) - 1
        body = ",".join([f"{talker}{kind}", str(len(chunks)), str(i + 1), *head, chunk,
                         str(fill if last else 0)])
        out.append(f"!{body}*{checksum(body)}")
    return out


def route_sentences(intent: RouteIntent, sequence: int, talker: str = TALKER) -> list[str]:
    """A route-information message for the own transponder: ``BBM`` message 8 (FI 27),
    or ``ABM`` message 6 (FI 28) to ``intent.destination``."""
    bits = binary_data_bits(intent)
    if intent.destination is None:
        return binary_sentences("BBM", 8, bits, sequence % 10, talker=talker)
    return binary_sentences("ABM", 6, bits, sequence % 4, destination=intent.destination,
                            talker=talker)


@dataclass
class BinaryCounts:
    """What became of the BBM/ABM sentences read."""

    sentences: int = 0
    messages: int = 0
    bad_checksum: int = 0
    malformed: int = 0
    dropped_parts: int = 0


@dataclass
class BinaryReader:
    """BBM and ABM sentences in (each with a matching checksum), whole messages out."""

    counts: BinaryCounts = field(default_factory=BinaryCounts)
    _pending: dict[tuple[str, int], list[list[str]]] = field(default_factory=dict)

    def feed(self, line: str) -> BinaryMessage | None:
        """One line; the message it completes (None: not a BBM/ABM, or not complete)."""
        match = _SENTENCE.match(line.strip())
        if match is None:
            return None
        self.counts.sentences += 1
        _, kind, body, given = match.groups()
        text = line.strip()
        if checksum(text[1:text.rindex("*")]) != given.upper():
            self.counts.bad_checksum += 1
            return None
        fields = body.split(",")
        if len(fields) != _FIELDS[kind] or not all(f.isdigit() for f in fields[:3]):
            self.counts.malformed += 1
            return None
        total, number, sequence = int(fields[0]), int(fields[1]), int(fields[2])
        key = (kind, sequence)
        if number == 1:
            self.counts.dropped_parts += len(self._pending.pop(key, []))
            self._pending[key] = []
            while len(self._pending) > MAX_PENDING:
                self.counts.dropped_parts += len(self._pending.pop(next(iter(self._pending))))
        parts = self._pending.get(key)
        if parts is None or number != len(parts) + 1 or not 1 <= number <= total <= 9:
            self.counts.malformed += 1 + (len(parts) if parts else 0)
            self._pending.pop(key, None)
            return None
        parts.append(fields)
        if number < total:
            return None
        del self._pending[key]
        return self._message(kind, parts)

    def _message(self, kind: str, parts: list[list[str]]) -> BinaryMessage | None:
        first, last = parts[0], parts[-1]
        try:
            data = "".join(p[-2] for p in parts)
            bits = _unarmour(data, int(last[-1]))
            if kind == "BBM":
                channel, message_id, destination = int(first[3]), int(first[4]), None
            else:
                destination, channel, message_id = int(first[3]), int(first[4]), int(first[5])
        except ValueError:
            self.counts.malformed += len(parts)
            return None
        if not 0 <= int(last[-1]) <= 5:
            self.counts.malformed += len(parts)
            return None
        self.counts.messages += 1
        return BinaryMessage(kind, message_id, bits, int(first[2]), channel, destination,
                             len(parts))


def transponder_sentences(message: BinaryMessage, mmsi: int, own: bool = True,
                          seq_id: int | None = None) -> list[str]:
    """What the transponder of ``mmsi`` transmits of a BBM/ABM message: the AIS
    message (its header and the binary data) as ``!AIVDO`` (``own``: its own
    station's report of it) or ``!AIVDM``."""
    header = header_bits(message.message_id, mmsi, message.destination, message.sequence)
    return message_sentences(header + message.bits, sentence_type="VDO" if own else "VDM",
                             seq_id=seq_id)
