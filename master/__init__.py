"""exocosim: co-simulation of an upper-limb human, an arm exoskeleton and a power tool."""

__version__ = "0.1.0"
