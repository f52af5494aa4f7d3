"""Exudyn adapters: the full car, the quarter cars, the native FDA element and the FMU coupling."""
