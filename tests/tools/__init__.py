"""Test tools that are not part of the shipped package: a viser wire client, a load test."""
