:- op(1201, xfx, foo).
