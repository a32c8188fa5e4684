"""Reader of osid run logs (MCAP, format in crates/capture/LOG_FORMAT.md).

Pure Python on top of the ``mcap`` package (and ``mcap-protobuf-support`` for the Foxglove
protobuf topics); it does not need the compiled extension, so the file also works on its own,
copied next to ``plot.py``::

    log = Log("run.mcap")
    log.topics()                                  # [(topic, schema name, encoding, count)]
    t, e = log.series("/controller", "tasks.hand.error_norm")
    t, q = log.series("/joint_states", "position")          # (N, n_joints)
    t, tf = log.frame_transforms()                # {link: (N, 7) [x y z qx qy qz qw]}
    log.truncated                                 # writer killed before the summary

Times are seconds of simulation time (log time / 1e9). A file without a valid footer (the writer
was killed) is read linearly up to the first broken record; what came before is kept.
"""
from __future__ import annotations

import io
import json
import os
import re
from typing import Any, Dict, Iterator, List, Optional, Tuple

import numpy as np
from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Footer, Message, Schema
from mcap.stream_reader import StreamReader

__all__ = ["Log", "parse_path", "lookup", "MISSING"]

MAGIC = b"\x89MCAP0\r\n"
_FOOTER_LEN = 1 + 8 + 20  # opcode, record length, summary_start, summary_offset_start, crc


def _protobuf_factory():
    from mcap_protobuf.decoder import DecoderFactory  # imported on first protobuf topic

    return DecoderFactory()


# ------------------------------------------------------------------------------- paths
_TOKEN = re.compile(r'\s*(?:\.?\s*"((?:[^"\\]|\\.)*)"|\.?([^.\[\]"]+)|\[\s*(-?\d+)\s*\])')


def parse_path(path: str) -> List[Any]:
    """Split a Foxglove-style message path into keys (str) and indices (int):
    ``tasks.hand.error_norm`` -> ['tasks', 'hand', 'error_norm'], ``position[3]`` ->
    ['position', 3]; a key with dots can be quoted: ``tasks."a.b".error_norm``."""
    out: List[Any] = []
    pos = 0
    path = path.strip()
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if m is None or m.end() == pos:
            raise ValueError(f"bad message path {path!r} at {pos}")
        quoted, key, index = m.groups()
        if index is not None:
            out.append(int(index))
        elif quoted is not None:
            out.append(quoted.replace('\\"', '"'))
        else:
            out.append(key.strip())
        pos = m.end()
    return out


MISSING = object()


def lookup(obj: Any, keys: List[Any]) -> Any:
    """Follow parsed path keys into a JSON value or a protobuf message; returns the module's
    ``MISSING`` sentinel when a key, index or field is absent (or the value is null)."""
    for k in keys:
        if obj is None:
            return MISSING
        if isinstance(k, int):
            try:
                obj = obj[k]
            except (IndexError, KeyError, TypeError):
                return MISSING
        elif isinstance(obj, dict):
            if k not in obj:
                return MISSING
            obj = obj[k]
        elif hasattr(obj, "DESCRIPTOR") and k in obj.DESCRIPTOR.fields_by_name:
            obj = getattr(obj, k)
        else:
            return MISSING
    if obj is None:
        return MISSING
    if hasattr(obj, "DESCRIPTOR") or isinstance(obj, (str, bytes, int, float, bool, dict, list)):
        return obj
    try:  # protobuf repeated field
        return list(obj)
    except TypeError:
        return obj


def _to_array(values: List[Any], fill_rows: List[bool]) -> np.ndarray:
    """Scalars -> (N,), lists -> (N, k) (ragged lists and missing rows padded with NaN),
    anything non-numeric -> object array."""
    present = [v for v, ok in zip(values, fill_rows) if ok]
    if present and all(isinstance(v, (list, tuple)) for v in present):
        width = max((len(v) for v in present), default=0)
        out = np.full((len(values), width), np.nan)
        try:
            for i, (v, ok) in enumerate(zip(values, fill_rows)):
                if ok:
                    out[i, : len(v)] = [np.nan if x is None else float(x) for x in v]
            return out
        except (TypeError, ValueError):
            return np.array(values, dtype=object)
    try:
        return np.array([float(v) if ok else np.nan for v, ok in zip(values, fill_rows)])
    except (TypeError, ValueError):
        return np.array([v if ok else None for v, ok in zip(values, fill_rows)], dtype=object)


# ------------------------------------------------------------------------------- recovery
def recover(src: "str | os.PathLike[str]", dst: "str | os.PathLike[str]") -> Dict[str, Any]:
    """Re-indexes a log cut by a crash: copies every whole record of ``src`` into a complete
    MCAP file ``dst`` (summary, chunk indexes, statistics, footer), which every MCAP reader then
    opens, including the seeking ones (``mcap.reader.make_reader``, Foxglove). Returns
    ``messages``, ``channels``, ``last_t`` (s) and ``stop_reason`` (why ``src`` was incomplete;
    None if it was whole). Also ``python -m osid recover SRC DST``."""
    from . import _osid

    return _osid.recover_log(os.fspath(src), os.fspath(dst))


# ------------------------------------------------------------------------------- reader
class Log:
    """One run log (MCAP file). Queries reopen the file, so a Log holds no file handle.

    ``truncated`` is True when the file does not end with a valid footer and summary (a writer
    killed mid-way); it is then read with a linear stream reader that stops at the first broken
    (cut or corrupt) record. JSON topics are decoded once and cached.
    """

    def __init__(self, path: "str | os.PathLike[str]") -> None:
        self.path = os.fspath(path)
        self._json_cache: Dict[str, List[Tuple[float, Any]]] = {}
        self._decoders: Dict[int, Any] = {}
        self._pb = None
        self._topics: Optional[List[Tuple[str, str, str, int]]] = None
        self._summary = None
        with open(self.path, "rb") as f:
            head = f.read(len(MAGIC))
            if head != MAGIC:
                if len(head) < len(MAGIC) and MAGIC.startswith(head):
                    self.truncated = True  # killed before (or while) writing the magic
                    return
                raise McapError(f"{self.path}: not an MCAP file")
            self.truncated = not self._has_footer(f)
            if not self.truncated:
                try:
                    f.seek(0)
                    self._summary = SeekingReader(f).get_summary()
                except Exception:  # a footer that points at garbage: read linearly
                    self.truncated = True

    @staticmethod
    def _has_footer(f: io.BufferedReader) -> bool:
        f.seek(0, io.SEEK_END)
        size = f.tell()
        if size < 2 * len(MAGIC) + _FOOTER_LEN:
            return False
        f.seek(size - len(MAGIC) - _FOOTER_LEN)
        tail = f.read(_FOOTER_LEN + len(MAGIC))
        return tail[-len(MAGIC):] == MAGIC and tail[0] == 0x02 and tail[1:9] == (20).to_bytes(8, "little")

    # --------------------------------------------------------------------- raw records
    def _raw(self, topic: Optional[str] = None) -> Iterator[Tuple[Optional[Schema], Channel, Message]]:
        """(schema, channel, message) of one topic (or all), in log-time order."""
        if not self.truncated and self._summary is not None:
            with open(self.path, "rb") as f:
                yield from SeekingReader(f).iter_messages(topics=None if topic is None else [topic])
            return
        # Linear read: keep everything up to the first broken record, then sort by log time.
        schemas: Dict[int, Schema] = {}
        channels: Dict[int, Channel] = {}
        out: List[Tuple[Optional[Schema], Channel, Message]] = []
        with open(self.path, "rb") as f:
            records = StreamReader(f, validate_crcs=True).records
            while True:
                try:
                    rec = next(records)
                except StopIteration:
                    break
                except Exception:  # cut or corrupt record: the end of what can be read
                    break
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    ch = channels.get(rec.channel_id)
                    if ch is not None and (topic is None or ch.topic == topic):
                        out.append((schemas.get(ch.schema_id), ch, rec))
                elif isinstance(rec, Footer):
                    break
        out.sort(key=lambda x: x[2].log_time)
        yield from out

    def _decode(self, schema: Optional[Schema], channel: Channel, data: bytes) -> Any:
        if channel.message_encoding == "json":
            return json.loads(data)
        if channel.message_encoding == "protobuf":
            key = channel.schema_id
            if key not in self._decoders:
                if self._pb is None:
                    self._pb = _protobuf_factory()
                dec = self._pb.decoder_for("protobuf", schema)
                if dec is None:
                    raise McapError(f"{channel.topic}: no protobuf schema to decode it with")
                self._decoders[key] = dec
            return self._decoders[key](data)
        raise McapError(f"{channel.topic}: unsupported message encoding {channel.message_encoding!r}")

    # --------------------------------------------------------------------- queries
    def topics(self) -> List[Tuple[str, str, str, int]]:
        """[(topic, schema name, message encoding, message count)], sorted by topic."""
        if self._topics is None:
            counts: Dict[Tuple[str, str, str], int] = {}
            s = self._summary
            if s is not None and s.statistics is not None:
                for cid, ch in s.channels.items():
                    sch = s.schemas.get(ch.schema_id)
                    key = (ch.topic, sch.name if sch else "", ch.message_encoding)
                    counts[key] = counts.get(key, 0) + s.statistics.channel_message_counts.get(cid, 0)
            else:
                for sch, ch, _ in self._raw():
                    key = (ch.topic, sch.name if sch else "", ch.message_encoding)
                    counts[key] = counts.get(key, 0) + 1
            self._topics = sorted((k[0], k[1], k[2], n) for k, n in counts.items())
        return list(self._topics)

    def messages(self, topic: str) -> Iterator[Tuple[float, Any]]:
        """(t [s], message) of one topic in time order: a dict for JSON channels, a protobuf
        message for protobuf channels."""
        if topic in self._json_cache:
            yield from self._json_cache[topic]
            return
        for sch, ch, msg in self._raw(topic):
            yield msg.log_time * 1e-9, self._decode(sch, ch, msg.data)

    def json(self, topic: str) -> List[Tuple[float, Any]]:
        """All messages of a JSON topic as [(t, dict)] (decoded once, cached)."""
        if topic not in self._json_cache:
            self._json_cache[topic] = list(self.messages(topic))
        return self._json_cache[topic]

    def series(self, topic: str, path: str, fill: bool = False) -> Tuple[np.ndarray, np.ndarray]:
        """Values at a message path over time: ``(t (N,), values)``. A scalar path gives (N,),
        an array path (``position``, ``com``) gives (N, k) (ragged arrays are NaN-padded).
        Ticks where the path is absent (or null) are skipped, or kept as NaN with ``fill=True``.
        Works on protobuf topics too (``transforms[0].translation.x``)."""
        keys = parse_path(path)
        src = self.json(topic) if self._is_json(topic) else self.messages(topic)
        ts: List[float] = []
        vals: List[Any] = []
        ok: List[bool] = []
        for t, m in src:
            v = lookup(m, keys)
            if v is MISSING and not fill:
                continue
            ts.append(t)
            vals.append(None if v is MISSING else v)
            ok.append(v is not MISSING)
        return np.asarray(ts, dtype=float), _to_array(vals, ok)

    def _is_json(self, topic: str) -> bool:
        if topic in self._json_cache:
            return True
        return any(tp == topic and enc == "json" for tp, _, enc, _ in self.topics())

    def model(self) -> Dict[str, Any]:
        """The ``/model`` message (robot, mass, joints with limits, …); {} if the log has none."""
        msgs = self.json("/model") if self._is_json("/model") else []
        return dict(msgs[0][1]) if msgs else {}

    def events(self) -> List[Dict[str, Any]]:
        """The ``/events`` messages ({t, kind, name, detail}); ``t`` is filled from the log time
        when a message lacks it."""
        out = []
        for t, m in (self.json("/events") if self._is_json("/events") else []):
            e = dict(m)
            if e.get("t") is None:
                e["t"] = t
            out.append(e)
        return out

    def frame_transforms(self, topic: str = "/tf") -> Tuple[np.ndarray, Dict[str, np.ndarray]]:
        """Link poses over time from ``foxglove.FrameTransforms``: ``(t (N,), {child frame:
        (N, 7) [x, y, z, qx, qy, qz, qw]})``; NaN rows where a link is absent at a tick."""
        ts: List[float] = []
        rows: Dict[str, Dict[int, List[float]]] = {}
        for i, (t, m) in enumerate(self.messages(topic)):
            ts.append(t)
            for tr in m.transforms:
                p, r = tr.translation, tr.rotation
                rows.setdefault(tr.child_frame_id, {})[i] = [p.x, p.y, p.z, r.x, r.y, r.z, r.w]
        poses = {}
        for link, by_tick in rows.items():
            a = np.full((len(ts), 7), np.nan)
            for i, r in by_tick.items():
                a[i] = r
            poses[link] = a
        return np.asarray(ts, dtype=float), poses

    def validate(self, topic: Optional[str] = None, limit: int = 10) -> List[str]:
        """Check JSON messages against their channel's ``jsonschema`` (needs the ``jsonschema``
        package); returns up to ``limit`` error strings, [] when everything conforms."""
        import jsonschema

        validators: Dict[int, Any] = {}
        errors: List[str] = []
        for sch, ch, msg in self._raw(topic):
            if ch.message_encoding != "json" or sch is None or sch.encoding != "jsonschema":
                continue
            if ch.schema_id not in validators:
                validators[ch.schema_id] = jsonschema.validators.validator_for(json.loads(sch.data))(
                    json.loads(sch.data))
            for err in validators[ch.schema_id].iter_errors(json.loads(msg.data)):
                errors.append(f"{ch.topic} t={msg.log_time * 1e-9:.6f}: {err.message}")
                if len(errors) >= limit:
                    return errors
        return errors

    def __repr__(self) -> str:
        return f"Log({self.path!r}{', truncated' if self.truncated else ''})"
