f(a.
