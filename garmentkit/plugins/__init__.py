"""Plugin system (pluggy): hook specifications, the plugin manager and the component registry."""
