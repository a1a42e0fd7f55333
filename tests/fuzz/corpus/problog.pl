0.7::burglary.
0.2::earthquake.
0.9::alarm :- burglary, earthquake.
0.6::a; 0.4::b :- c.
P::w(X) :- p(X, P).
1/3::d.
t(0.5)::e.
evidence(alarm, true).
query(burglary).
