"""Register: fit a model of the category to the observed cloud and carry the functional grasp.

Each method lives in its own module and returns :class:`skills.register.types.Registration`;
:mod:`skills.register.scaled_rigid` is the rigid-plus-per-axis-scale fallback.
"""
