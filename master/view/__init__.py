"""Seeing a run: its 3D scene (``scene``), a video and still images (``replay``), an offline web page
(``web``), plots of any recorded variables (``plot``), and the study with its image sequence
(``study``). A layer above ``master.paper``; only ``master.cli`` imports it."""
