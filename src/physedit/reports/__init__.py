"""Reports: metric records and their renderings as a terminal table, JSON (versioned) and JUnit XML."""

from physedit.reports.files import write_text_atomic
from physedit.reports.json_report import SCHEMA, SCHEMA_VERSION, report_to_dict, write_json
from physedit.reports.junit import junit_xml, write_junit
from physedit.reports.metric import Metric
from physedit.reports.terminal import format_table, format_value

__all__ = [
    "SCHEMA",
    "SCHEMA_VERSION",
    "Metric",
    "format_table",
    "format_value",
    "junit_xml",
    "report_to_dict",
    "write_json",
    "write_junit",
    "write_text_atomic",
]
