"""Thin rclpy nodes: each wraps one algorithm of ``fuzzy_apf_nav.core``."""
