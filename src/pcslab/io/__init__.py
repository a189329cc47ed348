"""Input and output: configs, VTU for ParaView, plots, tables and JSON summaries."""

from pcslab.io.files import write_json
from pcslab.io.vtu import read_vtu, write_vtu

__all__ = ["read_vtu", "write_json", "write_vtu"]
