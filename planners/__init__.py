"""planners: one action language, several planning backends behind one interface."""

__version__ = "0.1.0"
