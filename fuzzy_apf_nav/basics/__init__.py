"""What every layer may use (layer 0, imports no other part of the package).

Parameter schemas, range checks, angles and quaternions, the package's files.
"""
