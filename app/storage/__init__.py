"""Content-addressed file store, safe client file names, upload expansion (zip)."""
