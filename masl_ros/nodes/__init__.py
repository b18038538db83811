"""Thin rclpy nodes: translate parameters and messages, call the core."""
