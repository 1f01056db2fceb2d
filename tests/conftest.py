"""Root test configuration: the ROS domain ids a test module reserves are freed when it ends."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from ros_isolation import held_count, release_since


@pytest.fixture(autouse=True, scope='module')
def _domains_of_the_module() -> Iterator[None]:
    """Module scope, so a module's own long-lived fixtures (an echo process, a graph) keep their
    domain for all of its tests; set up first and torn down last, after those fixtures."""
    mark = held_count()
    yield
    release_since(mark)
