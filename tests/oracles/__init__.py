"""Test-only references that the product is checked against, imported by tests and benches."""
