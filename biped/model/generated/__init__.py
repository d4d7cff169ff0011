"""Numeric source generated from :mod:`biped.model.equations` (see :mod:`biped.model.codegen`)."""
