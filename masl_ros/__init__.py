"""masl_ros: model-assisted stochastic learning for robotic assembly (Marvel & Newman, 2011)."""
