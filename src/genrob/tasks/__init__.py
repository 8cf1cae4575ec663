"""Tasks: Gymnasium environments with observation, staged dense reward and success rules."""
