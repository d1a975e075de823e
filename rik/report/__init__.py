"""The book's own tables and figures (pandas and matplotlib). Not imported by ``import rik``."""
