"""The knee position loop of a prosthesis scenario: where it is (loop.py), its linear margins, bandwidth and
tuner (loop_analysis.py), frequency-response validation (freqresp.py), plots and `kneecosim analyze`."""
