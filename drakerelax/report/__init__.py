"""The HTML report of a result (page, scene, meshes, plots) and its pieces for notebooks."""

from drakerelax.report.page import report_html, write_report
from drakerelax.report.plots import figures, phase_plane_figure, plot_images, program_figure
from drakerelax.report.scene import scene_html, scene_iframe

__all__ = [
    "figures",
    "phase_plane_figure",
    "plot_images",
    "program_figure",
    "report_html",
    "scene_html",
    "scene_iframe",
    "write_report",
]
