"""Object categories and instances: the instance format, the splits and the provenance of what was derived."""
