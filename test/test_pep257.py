# Copyright bumper_mdp maintainers. Licensed under the Apache License, Version 2.0.
"""The standard ament pep257 lint test, as `ros2 pkg create` generates it."""

from ament_pep257.main import main
import pytest


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found code style errors / warnings'
