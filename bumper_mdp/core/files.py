"""Reading the YAML files the package takes (models, rooms)."""

from bumper_mdp.core.errors import InputError


def read_yaml(path, field, error=InputError):
    """Read a YAML file; ``error(field, path, reason)`` if it is missing or not YAML."""
    import yaml
    try:
        with open(path, encoding='utf-8') as f:
            return yaml.safe_load(f)
    except OSError as e:
        raise error(field, str(path), e.strerror or str(e)) from None
    except yaml.YAMLError as e:
        raise error(field, str(path), f'not valid YAML: {e}'.replace('\n', ' ')) from None
