"""Reading the YAML files the package takes (models, rooms)."""

import os
from typing import Any, Type

from bumper_mdp.io.errors import InputError

#: Limits of a file read here: a model or a room is a few kilobytes of plain lists.
MAX_BYTES = 10_000_000
MAX_DEPTH = 50


def _loader() -> Any:
    """Return a safe loader that takes no aliases (no "billion laughs") nor deep nesting."""
    import yaml
    from yaml.events import AliasEvent

    class Bounded(yaml.SafeLoader):  # type: ignore[misc]  # (PyYAML has no types here)
        depth = 0

        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(AliasEvent):
                event = self.peek_event()
                raise yaml.composer.ComposerError(
                    None, None, 'aliases (*name) are not taken here: write the value out',
                    event.start_mark)
            self.depth += 1
            if self.depth > MAX_DEPTH:
                raise yaml.composer.ComposerError(
                    None, None, f'nested deeper than {MAX_DEPTH} levels',
                    self.peek_event().start_mark)
            try:
                return super().compose_node(parent, index)
            finally:
                self.depth -= 1
    return Bounded


def read_yaml(path: 'os.PathLike[str] | str', field: str,
              error: Type[InputError] = InputError) -> Any:
    """
    Read a YAML file; ``error(field, path, reason)`` if it cannot be taken.

    Missing, not YAML, larger than ``MAX_BYTES``, nested deeper than ``MAX_DEPTH``,
    or holding an alias: each is one clear error, never a hang or a traceback.
    """
    import yaml
    try:
        size = os.path.getsize(path)
        if size > MAX_BYTES:
            raise error(field, str(path), f'is {size} bytes, more than a model or a room '
                        f'can be ({MAX_BYTES})')
        with open(path, encoding='utf-8') as f:
            return yaml.load(f, Loader=_loader())  # noqa: S506 - a bounded SafeLoader
    except OSError as e:
        raise error(field, str(path), e.strerror or str(e)) from None
    except UnicodeDecodeError as e:
        raise error(field, str(path), f'not UTF-8 text ({e.reason})') from None
    except yaml.YAMLError as e:
        raise error(field, str(path), f'not valid YAML: {e}'.replace('\n', ' ')[:300]) \
            from None
    except RecursionError:
        raise error(field, str(path), 'nested too deeply') from None
