p.
:- halt.
q.
