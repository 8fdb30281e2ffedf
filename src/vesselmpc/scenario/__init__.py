"""The scenario: its schema, loading, checks, geodetic input and the vessels it names."""
