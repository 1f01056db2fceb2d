"""Graph tooling on top of the stack: the launcher (scripts/launch.py), composition, the recorder
and bag-replay driver nodes, Fast DDS shared-memory cleanup, and the scenarios
(``share/mfi_bringup/scenarios``). Nothing below this package imports it.
"""
