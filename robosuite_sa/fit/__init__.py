"""Learning the human model from recorded inputs (issue 20)."""
