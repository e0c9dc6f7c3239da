"""Self-contained reports built from result objects (HTML with embedded PNGs, and Markdown).

* :mod:`.html`: the identification report of ``minirotor identify --report`` and ``minirotor demo``.
* :mod:`.vehicle`: the vehicle-model report of ``minirotor report`` (:func:`vehicle_report`).
* :mod:`.document`: the small document model both render through.
"""
