"""Presentation: study results to markdown, CSV, PNG and HTML.

Nothing here computes physics: each module turns a
``ngt_fullcar.studies.base.Result`` (and, for the reports, the stored time
series of its runs) into files. ``.fmt`` formats numbers, ``.markdown`` writes
tables, ``.plots`` draws figures (matplotlib, Agg), ``.html`` renders Jinja2
templates with autoescaping. Every file states the command that wrote it.
"""
