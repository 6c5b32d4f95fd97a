"""
rosbag2 recordings in MCAP storage, written and read with the pure-Python ``rosbags``.

The recorder writes the messages it received as CDR (what ``ros2 bag record`` would
store) into ``<dir>/<name>/<name>.mcap`` plus ``metadata.yaml``, so ``ros2 bag
info``, ``ros2 bag play``, Foxglove and the ``mcap`` readers open it. Each finished
presentation flushes a chunk to disk; the summary and ``metadata.yaml`` are written
when the recorder stops.
"""

from dataclasses import dataclass
import json
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import Presentation, presentation_from_obj, read_jsonl

PRESENTATIONS_TOPIC = 'presentations'
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def chunk_storage(writer: Any) -> Any:
    """
    Return the MCAP storage object behind a rosbags Writer, whose chunks ``flush`` closes.

    rosbags has no public call to end a chunk early, so this reaches into its
    storage (``close_chunk``, ``chunk.bio``, ``bio``), which requirements.txt pins;
    if a rosbags release moves them, recording refuses to start rather than
    silently keeping presentations in memory only.
    """
    storage = getattr(writer, 'storage', None)
    missing = [name for name in ('close_chunk', 'chunk', 'bio')
               if not hasattr(storage, name)]
    if storage is None or missing or not hasattr(storage.chunk, 'bio'):
        import rosbags
        raise RuntimeError(f'rosbags {getattr(rosbags, "__version__", "?")}: its MCAP writer '
                           f'has no {missing or ["chunk.bio"]}; bumper_mdp needs the '
                           'rosbags version pinned in requirements.txt to flush chunks')
    return storage


@dataclass(frozen=True)
class TopicQos:
    """The QoS a topic is offered with on replay (rosbag2's ``offered_qos_profiles``)."""

    reliable: bool = True
    transient_local: bool = False
    depth: int = 10

    def rosbags(self) -> Any:
        """Return it as a rosbags ``Qos`` (rmw's numbering; no deadline, no lifespan)."""
        from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                        QosReliability, QosTime)
        never = QosTime(0, 0)
        return Qos(QosHistory.KEEP_LAST, self.depth,
                   QosReliability.RELIABLE if self.reliable else QosReliability.BEST_EFFORT,
                   QosDurability.TRANSIENT_LOCAL if self.transient_local
                   else QosDurability.VOLATILE, never, never, QosLiveliness.AUTOMATIC, never,
                   False)


class BagWriter:
    """
    Write raw CDR messages per topic; ``flush()`` puts what was written on disk.

    Each topic's first ``write`` may say the QoS it is to be played back with
    (:class:`TopicQos`): ``ros2 bag play`` then offers it, so a transient-local
    subscriber (the learner's ``presentations``) matches the player.
    """

    def __init__(self, path: 'os.PathLike[str] | str') -> None:
        self.path = str(path)
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._storage = chunk_storage(self._writer)
        self._connections: Dict[str, Any] = {}

    def write(self, topic: str, msgtype: str, data: bytes, stamp_ns: int,
              qos: Optional[TopicQos] = None) -> None:
        """Write one serialized message (``msgtype`` like ``std_msgs/msg/Header``)."""
        conn = self._connections.get(topic)
        if conn is None:
            conn = self._writer.add_connection(
                topic, msgtype, typestore=TYPESTORE,
                offered_qos_profiles=() if qos is None else (qos.rosbags(),))
            self._connections[topic] = conn
        self._writer.write(conn, int(stamp_ns), bytes(data))

    def flush(self) -> None:
        """Close the pending chunk and fsync, so everything written so far is on disk."""
        storage = self._storage
        if storage.chunk.bio.tell():
            storage.close_chunk()
            storage.bio.flush()
            os.fsync(storage.bio.fileno())

    def close(self) -> None:
        """Write the summary and metadata.yaml."""
        self._writer.close()


def read_bag_presentations(given: 'os.PathLike[str] | str', states: Sequence[str],
                           decisions: Sequence[str]) -> Tuple[List[Presentation], List[str]]:
    """Presentations recorded on the ``presentations`` topic; ``(list, errors)``."""
    path = str(given)
    if path.endswith('.mcap'):
        path = os.path.dirname(path) or '.'
    good: List[Presentation] = []
    errors: List[str] = []
    try:
        reader = Reader(path)
        reader.open()
    except Exception as e:  # rosbags raises several types for unreadable bags
        raise InputError('FILE', path, f'not a readable rosbag2: {e}') from None
    try:
        conns = [c for c in reader.connections if c.topic.lstrip('/').endswith(
            PRESENTATIONS_TOPIC)]
        for n, (conn, _, raw) in enumerate(reader.messages(connections=conns), 1):
            try:
                msg: Any = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
                text = msg.data
                good.append(presentation_from_obj(json.loads(text), states, decisions))
            except (InputError, ValueError) as e:
                errors.append(f'{path}:{conn.topic}#{n}: {e}')
    finally:
        reader.close()
    return good, errors


def read_presentations(path: 'os.PathLike[str] | str', states: Sequence[str],
                       decisions: Sequence[str]) -> Tuple[List[Presentation], List[str]]:
    """Presentations from a JSONL file or a rosbag2 recording; ``(list, errors)``."""
    if str(path).endswith(('.jsonl', '.json')):
        return read_jsonl(path, states, decisions)
    return read_bag_presentations(path, states, decisions)
