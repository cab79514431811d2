# An empty configuration: the default of train.launch's config:= argument (no overrides).
{}
