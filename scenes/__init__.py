"""Scenes as data: the file format and its validation, the survey, the showcases."""
