"""The stages: the only modules that read a study config or the results store, or write
files. Each reads its inputs, calls the pure code below it and writes in one store
transaction; :mod:`.records` is the store's schema (one reader and one writer each).
"""
