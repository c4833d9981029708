"""Central pattern generators: coupled oscillators (Eqs 9-12) and CPGs declared as data."""
from cpg_lab.cpg.network import CPGNetwork

__all__ = ["CPGNetwork"]
