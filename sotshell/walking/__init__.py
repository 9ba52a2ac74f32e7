"""Walking references from footsteps by ZMP preview control (Kajita et al. 2003), plain numpy.

``PreviewController`` is the cart-table model under preview control, ``footsteps`` holds the
jrl-walkgen ``:stepseq`` convention and its validation, ``WalkingPatternGenerator`` is the
engine a ``PatternGenerator`` entity wraps.
"""

from .footsteps import (
    Footstep,
    StepLimits,
    closing_triple,
    parse_triples,
    plan_relative,
    plan_stepseq,
    planar_pose,
    relative_triple,
    velocity_triples,
)
from .generator import PARAMETER_NAMES, PARAMETERS, Parameter, WalkingPatternGenerator
from .preview import PreviewController, PreviewGains, clear_gain_cache, preview_gains
from .step_adjustment import StepAdjustment, StepAdjustmentGains, adjust_footstep

__all__ = [
    "Footstep",
    "StepLimits",
    "closing_triple",
    "parse_triples",
    "plan_relative",
    "plan_stepseq",
    "planar_pose",
    "relative_triple",
    "velocity_triples",
    "PARAMETER_NAMES",
    "PARAMETERS",
    "Parameter",
    "WalkingPatternGenerator",
    "PreviewController",
    "PreviewGains",
    "clear_gain_cache",
    "preview_gains",
    "StepAdjustment",
    "StepAdjustmentGains",
    "adjust_footstep",
]
