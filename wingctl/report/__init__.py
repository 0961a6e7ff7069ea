"""The PDF design report (typst, built in-process) and its content.

:func:`build_report` runs the paper's studies for a wing, writes the figures
as SVG and the numbers as JSON beside the typst template
(``reports/templates/report.typ``) and compiles them to PDF.
"""

from .build import DEFAULT_OUTPUT, build_report
from .content import collect, config_hash

__all__ = ["DEFAULT_OUTPUT", "build_report", "collect", "config_hash"]
