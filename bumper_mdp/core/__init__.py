"""ROS-free core: controlled Markov chains, direct and inverse problems."""

from bumper_mdp.core.errors import InputError, ModelError, MultichainError
from bumper_mdp.core.model import ControlledMarkovChain, load_model

__all__ = [
    'ControlledMarkovChain', 'InputError', 'ModelError', 'MultichainError', 'load_model',
]
