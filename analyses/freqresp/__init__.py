"""Frequency response of any scenario (`kneecosim freqresp`): an excitation added at an input port, the
response of chosen outputs estimated line by line with coherence, optionally against a user's linear model.
The estimator (estimate.py) is also what the knee-loop validation (analyses/knee_loop/freqresp.py) uses."""
