"""Numeric source generated from :mod:`biped.equations` (see :mod:`biped.codegen`)."""
