"""Slugs interoperability: ``.structuredslugs`` writer and reader, ``.slugsin`` reader, all to/from ``GR1Spec``."""

from .detect import SLUGSIN, STRUCTURED, detect_format, read_slugs_file, read_slugs_text
from .slugsin_reader import read_slugsin, read_slugsin_text
from .structured_reader import read_structuredslugs, read_structuredslugs_text
from .structured_writer import slugs_names, to_structuredslugs

__all__ = ["SLUGSIN", "STRUCTURED", "detect_format", "read_slugs_file", "read_slugs_text",
           "read_slugsin", "read_slugsin_text", "read_structuredslugs",
           "read_structuredslugs_text", "slugs_names", "to_structuredslugs"]
