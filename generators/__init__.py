"""Walking pattern generators, one module each; each is registered through an entry point."""
