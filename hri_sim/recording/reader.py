"""Reading a recording back with Rerun's chunk reader (no viewer): every scalar
series, the properties, the image counts and the series styles of one recording in a
file. It knows no scenario: ``hri-sim inspect`` (hri_sim.commands.inspect) tells a
session's recording from an assistive run's by the application id and hands it to
hri_sim.recording.session_inspect or hri_sim.assist.inspect."""

from __future__ import annotations

import warnings
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.infra.errors import InputFileError, first_line
from hri_sim.infra.files import check_regular_file

SCALARS = "Scalars:scalars"
VIDEO_SAMPLE = "VideoStream:sample"
#: The application ids of a session's recordings (hri_sim.recording.recorder.APPLICATION_ID) and
#: of ``hri-sim assist``'s; a recording of any other is another program's.
#: What a path that is neither a regular file nor a folder is, by what stat says of it.
@dataclass
class Series:
    steps: list = field(default_factory=list)
    values: list = field(default_factory=list)

    def ordered(self) -> tuple[np.ndarray, list]:
        order = np.argsort(np.asarray(self.steps), kind="stable")
        return np.asarray(self.steps)[order], [self.values[i] for i in order]


@dataclass
class RecordingContents:
    path: Path
    properties: dict
    series: dict[str, Series]
    images: dict[str, int]              # camera frames by camera: images or video samples
    entities: set[str]
    application_id: str = ""
    #: Series styles (static SeriesLines) by entity: names, colours (0xRRGGBBAA), widths.
    styles: dict[str, dict] = field(default_factory=dict)
    recording_id: str = ""
    name: str | None = None             # the recording's name in a viewer, if it has one

    def steps_and_values(self, path: str) -> tuple[np.ndarray, np.ndarray]:
        """A one-value-per-row series: (steps, values) in step order."""
        steps, values = self.series[path].ordered()
        return steps, np.array([v[0] for v in values], dtype=float)

    def scalar(self, path: str) -> np.ndarray:
        """A one-value-per-row series as an array in step order."""
        if path not in self.series:
            raise InputFileError(f"{self.path}: not a session recording (no {path})")
        _, values = self.series[path].ordered()
        return np.array([v[0] for v in values], dtype=float)


def refuse_what_is_not_a_file(path: Path) -> None:
    """One InputFileError for a path that is missing or not a regular file, before Rerun's
    reader opens it (hri_sim.infra.files)."""
    try:
        check_regular_file(path, "a recording")
    except InputFileError as exc:
        if Path(path).is_dir():     # say what to give instead
            raise InputFileError(f"{path}: a folder, not a recording (give the .rrd file)") \
                from None
        raise exc from None


def recording_ids(path: str | Path) -> list[str]:
    """The ids of the recordings a file holds, in the file's order (one for a session's
    file; several for a study's ``--save`` or a live receiver's file)."""
    import rerun.chunk as rrc
    refuse_what_is_not_a_file(Path(path))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return [s.recording_id for s in rrc.RrdReader(Path(path)).recordings()]
    except Exception as exc:  # noqa: BLE001 - the reader's errors are not typed
        raise InputFileError(f"{path}: not a readable recording ({first_line(exc)})") from None


def read_recording(path: str | Path, require_complete: bool = True,
                   recording_id: str | None = None) -> RecordingContents:
    """Every scalar series, the properties and image counts of a recording.

    require_complete: refuse a recording without its final 'complete' property (the
    mark every hri-sim recording writes last: without it, a truncated or unfinished
    file); pass False to read any recording.
    recording_id: which of the file's recordings (needed when it holds several).
    """
    import rerun.chunk as rrc
    path = Path(path)
    refuse_what_is_not_a_file(path)
    # The reader warns about damaged files before failing on them; the error below
    # is the one line the user gets.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        contents = _read(path, rrc, recording_id)
    if require_complete:
        check_complete(contents)
    return contents


def check_complete(contents: RecordingContents) -> None:
    """An InputFileError unless the recording holds its final 'complete' property."""
    if "complete" not in contents.properties:
        raise InputFileError(f"{contents.path}: truncated or unfinished recording (no 'complete' "
                        f"marker)")


def _read(path: Path, rrc, recording_id: str | None) -> RecordingContents:
    series: dict[str, Series] = defaultdict(Series)
    properties: dict[str, dict] = {}
    images: dict[str, int] = defaultdict(int)
    entities: set[str] = set()
    application_id = ""
    styles: dict[str, dict] = {}
    name = None
    try:
        reader = rrc.RrdReader(path)
        stores = reader.recordings()
        if not stores:
            raise InputFileError(f"{path}: not a recording (no recording store in the file)")
        ids = ", ".join(s.recording_id for s in stores)
        if recording_id is not None:
            chosen = [s for s in stores if s.recording_id == recording_id]
            if not chosen:
                raise InputFileError(f"{path}: holds no recording {recording_id} (it holds "
                                f"{len(stores)}: {ids})")
            store = chosen[0]
        elif len(stores) > 1:
            raise InputFileError(f"{path}: holds {len(stores)} recordings (a study's --save, or "
                            f"merged files); name one with --recording ID: {ids}")
        else:
            store = stores[0]
        application_id = store.application_id or ""
        for chunk in reader.stream(store=store):
            entity = chunk.entity_path.lstrip("/")
            batch = chunk.to_record_batch()
            names = batch.schema.names
            if entity == "__properties" and "RecordingInfo:name" in names:
                name = batch.column("RecordingInfo:name").to_pylist()[-1][0]
                continue
            if entity.startswith("__properties/"):
                key = entity.split("/", 1)[1]
                properties[key] = {n: batch.column(n).to_pylist()[0] for n in names
                                   if not n.startswith("rerun.")}
                continue
            if entity.startswith("__"):
                continue
            components = [n for n in names if not n.startswith("rerun.")]
            if components and all(n.startswith("SeriesLines:") for n in components):
                # A style says how a series is drawn; it is not itself recorded data.
                styles[entity] = {n.split(":", 1)[1]: batch.column(n).to_pylist()[-1]
                                  for n in components}
                continue
            entities.add(entity)
            if entity.startswith("cameras/") and entity.endswith("/image"):
                images[entity.split("/")[1]] += batch.num_rows
            elif entity.startswith("cameras/") and VIDEO_SAMPLE in names:
                # A camera's video stream: its frames are its samples (not its static codec).
                images[entity.split("/")[1]] += batch.num_rows - batch.column(VIDEO_SAMPLE).null_count
            elif SCALARS in names and "step" in names:
                s = series[entity]
                s.steps.extend(batch.column("step").to_pylist())
                s.values.extend(batch.column(SCALARS).to_pylist())
    except InvalidInput:
        raise
    except Exception as exc:  # noqa: BLE001 - the reader's errors are not typed
        raise InputFileError(f"{path}: not a readable recording ({first_line(exc)})") from None
    return RecordingContents(path=path, properties={k: _unwrap(v) for k, v in properties.items()},
                             series=dict(series), images=dict(images), entities=entities,
                             application_id=application_id, styles=styles,
                             recording_id=store.recording_id, name=name)


def _unwrap(values: dict) -> dict:
    """AnyValues come back as one-element lists."""
    return {k.split(":")[-1]: (v[0] if isinstance(v, list) and len(v) == 1 else v)
            for k, v in values.items()}
