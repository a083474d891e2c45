"""Fuzzy-Artificial-Potential-Field navigation of a differential-drive robot."""
