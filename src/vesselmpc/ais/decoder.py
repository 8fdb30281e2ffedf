"""NMEA 0183 AIVDM/AIVDO lines to AIS reports, with an account of every line.

pyais parses each sentence (``NMEASentenceFactory``: fields, checksum, NMEA 4.10 tag
block) and decodes the assembled payload (``AISSentence.assemble_from_iterable``,
``decode``); this module does the line bookkeeping pyais' streams do silently, so that
every non-blank line lands in exactly one bucket:

- ``decoded`` messages (a two-sentence type 5 is one message from two lines),
- ``bad_checksum``: the sentence's (or its tag block's) checksum does not match,
- ``malformed``: truncated (no ``*hh`` end), too few fields, a payload pyais cannot
  decode or that is shorter than its type needs, an unreadable time prefix, and the
  fragments of multi-sentence messages that never complete (out of order, missing a
  part, superseded by a new first part, or still open at :meth:`AisDecoder.finish`),
- ``non_ais``: anything that is not a VDM/VDO sentence (``$GPGGA``, text, ...).

Multi-sentence messages are assembled per (talker and type, channel, sequence id,
fragment count), fragments in order, as NMEA 0183 requires. A decoded message of a
type not used here (4, 21, ...) is counted as decoded and yields no report. Route
information (IMO SN.1/Circ.289: type 8 DAC 1 FI 27, type 6 DAC 1 FI 28) with a UTC
receiver time is kept on :attr:`AisDecoder.routes` (:mod:`vesselmpc.ais.route_info`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field

from pyais.exceptions import AISBaseException
from pyais.messages import AISSentence, NMEASentenceFactory

from vesselmpc.ais.receiver_time import MinuteClock, parse_time_prefix, tag_time
from vesselmpc.ais.reports import (
    MIN_PAYLOAD_BITS,
    Report,
    reports_from_message,
    utc_second_of,
)
from vesselmpc.ais.route_info import (
    RouteIntent,
    RouteMessageError,
    is_route_message,
    route_from_message,
)

_SENTENCE = re.compile(r"^[!$][A-Z0-9]{2}[A-Z]{3},.*\*[0-9A-Fa-f]{2}$")
_START = re.compile(r"\\|![A-Z0-9]{2}VD[MO],", re.IGNORECASE)
_AIS_TYPES = ("VDM", "VDO")
MAX_PENDING = 64
"""Most multi-sentence messages assembled at once (a hostile stream cannot grow the
table: the oldest open message is dropped, its fragments counted malformed)."""


@dataclass
class AisCounts:
    """How the lines of a source were used.

    ``lines``: the non-blank lines read, each in a ``decoded`` message (which counts
    messages: a two-sentence type 5 is one) or counted as ``bad_checksum``,
    ``malformed`` or ``non_ais`` (the module docstring); ``tracks``: the ships tracked
    from them (filled in by the feed that tracks them, 0 here).
    """

    lines: int = 0
    decoded: int = 0
    bad_checksum: int = 0
    malformed: int = 0
    non_ais: int = 0
    tracks: int = 0
    decoded_lines: int = 0
    """Lines that went into decoded messages (not reported: ``lines`` is this plus
    ``bad_checksum``, ``malformed`` and ``non_ais``, once open fragments are closed)."""

    def as_dict(self) -> dict[str, int]:
        return {"lines": self.lines, "decoded": self.decoded,
                "bad_checksum": self.bad_checksum, "malformed": self.malformed,
                "non_ais": self.non_ais, "tracks": self.tracks}


@dataclass
class _Pending:
    parts: list[AISSentence] = field(default_factory=list)


class AisDecoder:
    """Feed lines (with or without receiver time), get reports; :attr:`counts` says
    what became of each line.

    Lines without a receiver time (in the line, or given to :meth:`feed`) get one
    rebuilt from the reports' UTC seconds
    (:class:`~vesselmpc.ais.receiver_time.MinuteClock`, relative s).
    """

    def __init__(self) -> None:
        self.counts = AisCounts()
        self._pending: dict[tuple[str, str, int, int], _Pending] = {}
        self._clock = MinuteClock()
        self.routes: list[tuple[float, RouteIntent]] = []
        """Route-information messages decoded so far, ``(received UTC s, route)``, in
        order of arrival (a reader takes them off: :meth:`take_routes`)."""
        self.bad_routes = 0
        """Route-information messages whose fields are out of range (not kept)."""

    def take_routes(self) -> list[tuple[float, RouteIntent]]:
        """The route messages decoded since the last call."""
        out, self.routes = self.routes, []
        return out

    def feed(self, line: str | bytes, received: float | None = None) -> list[Report]:
        """Reports from one line; ``received`` is its arrival time (s), if known.

        A time in the line itself (tag block ``c:`` or a prefix) takes precedence.
        """
        text = _text(line)
        if text is None:
            self.counts.lines += 1
            self.counts.malformed += 1
            return []
        text = text.strip()
        if not text:
            return []
        self.counts.lines += 1
        start = _sentence_start(text)
        if start is None:
            self.counts.non_ais += 1
            return []
        prefix, body = text[:start], text[start:]
        stamp = received
        if prefix.strip():
            stamp = parse_time_prefix(prefix)
            if stamp is None:
                self.counts.malformed += 1
                return []
        return self._sentence(body, stamp)

    def feed_lines(self, lines: Iterable[str | bytes]) -> list[Report]:
        """Reports from many lines (then :meth:`finish` for open fragments)."""
        out: list[Report] = []
        for line in lines:
            out.extend(self.feed(line))
        return out

    def finish(self) -> None:
        """Count the fragments of multi-sentence messages still open as malformed."""
        for pending in self._pending.values():
            self.counts.malformed += len(pending.parts)
        self._pending.clear()

    def _sentence(self, body: str, received: float | None) -> list[Report]:
        sentence_part = body
        if body.startswith("\\"):
            end = body.find("\\", 1)
            if end < 0:
                self.counts.malformed += 1
                return []
            sentence_part = body[end + 1:]
        if sentence_part[3:6].upper() not in _AIS_TYPES:
            self.counts.non_ais += 1
            return []
        if not _SENTENCE.match(sentence_part):
            self.counts.malformed += 1  # truncated: no *hh checksum at the end
            return []
        try:
            sentence = NMEASentenceFactory.produce(body.encode("ascii"))
        except (AISBaseException, ValueError, UnicodeEncodeError):
            self.counts.malformed += 1
            return []
        if not isinstance(sentence, AISSentence):
            self.counts.non_ais += 1
            return []
        if sentence.tag_block is not None:
            sentence.tag_block.init()
            if not sentence.tag_block.is_valid:
                self.counts.bad_checksum += 1
                return []
            stamp = tag_time(sentence.tag_block.receiver_timestamp)
            if stamp is not None:
                received = stamp
        if not sentence.is_valid:
            self.counts.bad_checksum += 1
            return []
        parts = self._assemble(sentence)
        if parts is None:
            return []
        return self._decode(parts, received)

    def _assemble(self, sentence: AISSentence) -> list[AISSentence] | None:
        """All parts of the message once its last part arrives, else None."""
        if sentence.frag_cnt == 1:
            return [sentence]
        key = (f"{sentence.talker_id}{sentence.type}", sentence.channel,
               -1 if sentence.seq_id is None else int(sentence.seq_id), sentence.frag_cnt)
        pending = self._pending.get(key)
        if sentence.frag_num == 1:
            if pending is not None:  # a new message starts: the old one is lost
                self.counts.malformed += len(pending.parts)
            self._pending[key] = _Pending([sentence])
            if len(self._pending) > MAX_PENDING:
                oldest = next(iter(self._pending))
                self.counts.malformed += len(self._pending.pop(oldest).parts)
            return None
        if pending is None or sentence.frag_num != len(pending.parts) + 1:
            self.counts.malformed += 1 + (len(pending.parts) if pending else 0)
            self._pending.pop(key, None)
            return None
        pending.parts.append(sentence)
        if len(pending.parts) < sentence.frag_cnt:
            return None
        del self._pending[key]
        return pending.parts

    def _decode(self, parts: list[AISSentence], received: float | None) -> list[Report]:
        nlines = len(parts)
        own = parts[0].type == "VDO"
        try:
            assembled = AISSentence.assemble_from_iterable(parts)
            bits = len(assembled.payload) * 6 - parts[-1].fill_bits
            msg = assembled.decode()
            msg_type = int(getattr(msg, "msg_type", 0) or 0)
        except Exception:  # untrusted input through a third-party decoder: never crash
            self.counts.malformed += nlines
            return []
        if bits < MIN_PAYLOAD_BITS.get(msg_type, 0):
            self.counts.malformed += nlines
            return []
        self.counts.decoded += 1
        self.counts.decoded_lines += nlines
        utc_clock = received is not None
        if received is not None and is_route_message(msg):
            try:
                self.routes.append((float(received), route_from_message(msg, received)))
            except RouteMessageError:
                self.bad_routes += 1
            return []
        if received is None:
            received = self._clock.observe(utc_second_of(msg))
        try:
            return reports_from_message(msg, received, own=own, utc_clock=utc_clock)
        except (TypeError, ValueError):
            return []


def _text(line: str | bytes) -> str | None:
    if isinstance(line, str):
        return line
    try:
        return line.decode("ascii")
    except UnicodeDecodeError:
        return None


def _sentence_start(text: str) -> int | None:
    """Index of the tag block or AIS sentence start in a line; None if there is none."""
    match = _START.search(text)
    return None if match is None else match.start()


def decode_lines(lines: Iterable[str | bytes]) -> tuple[list[Report], AisCounts]:
    """All reports of a finite sequence of lines and the line counts."""
    decoder = AisDecoder()
    reports = decoder.feed_lines(lines)
    decoder.finish()
    return reports, decoder.counts
