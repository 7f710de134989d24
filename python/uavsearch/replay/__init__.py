"""Replays of missions: record files with their metadata, GIF and MP4
animations, and a self-contained interactive HTML viewer (one record, or two
side by side in step)."""

from .record import FORMAT_VERSION, Record, RecordError, RecordWriter, as_record

__all__ = ["FORMAT_VERSION", "Record", "RecordError", "RecordWriter", "as_record"]
