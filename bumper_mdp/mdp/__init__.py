"""The controlled Markov chain and its direct and inverse problems (no ROS)."""

from bumper_mdp.io.errors import InputError, ModelError, MultichainError
from bumper_mdp.mdp.model import ControlledMarkovChain, load_model

__all__ = [
    'ControlledMarkovChain', 'InputError', 'ModelError', 'MultichainError', 'load_model',
]
