"""The rosbag2 layout our bags follow, as plain constants (no rosbags import): what a scenario
check needs (the launcher validates `record.storage` without loading the bag library) and what
mfi_common.bags writes."""

from __future__ import annotations

from collections.abc import Mapping

#: rosbag2 metadata version written (Jazzy's, the latest rosbags writes).
BAG_VERSION = 9
#: File suffix of each storage plugin, by its rosbag2 storage id, as rosbag2 names the files.
STORAGE_SUFFIX: Mapping[str, str] = {'mcap': '.mcap', 'sqlite3': '.db3'}
