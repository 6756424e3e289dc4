"""Robot descriptions: model loading, foot geometry, limits, nominal posture."""
