"""Metric kinds of the gait studies (registered by analyses.plugin): RMSE, RMSE per gait phase, saturation."""
