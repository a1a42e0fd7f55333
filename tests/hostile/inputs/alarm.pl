0.1::burglary.  0.2::earthquake.  0.7::hears_alarm(john).
alarm :- burglary.
alarm :- earthquake.
calls(X) :- alarm, hears_alarm(X).
evidence(calls(john)).
query(burglary).
