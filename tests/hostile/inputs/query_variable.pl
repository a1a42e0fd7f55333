0.5::a.
query(X).
