p.
/* this comment is never closed
q.
