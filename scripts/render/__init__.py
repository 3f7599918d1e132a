"""burden render: ParaView pictures of a run (docs/render.md). Everything here but scene.py runs
under plain python3; scene.py runs under ParaView's pvbatch."""
