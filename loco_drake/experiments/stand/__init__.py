"""Standing balance of the humanoid under the whole-body QP, with an optional torso push."""
