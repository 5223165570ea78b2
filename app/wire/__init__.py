"""What crosses the network: every client message's gate, and viser's internals in one place.

- :mod:`.inbound`: the gate every client message passes (type, size, range, budgets)
  before viser stores, relays or echoes it; put together from :mod:`.values` (the checks
  of a value), :mod:`.message_checks` (the checks of each message type) and
  :mod:`.budgets` (what it keeps of each client: budgets, counts, the log line);
- :mod:`.controls`: every control added, registered with the gate and bound in one call;
- :mod:`.viser_compat`: the viser internals the app relies on, checked at start-up;
- :mod:`.receive_loop`: the gated receive loop that puts the gate in front of viser's
  dispatch (and refuses websockets before their handshake);
- :mod:`.offline`: a viser server that opens no socket, for recording a published page;
- :mod:`.admission`: who may connect (per device and for the whole class);
- :mod:`.devices`: which device a connection is (one device is one student);
- :mod:`.quiet_logs`: the server's log kept readable when clients misbehave;
- :mod:`.presence`, :mod:`.memory`: tabs arriving and leaving (no departure lost), and the
  memory of tabs that left handed back to the system.

It imports viser and the library (``gyrodemo``), nothing else of the app; every other part
of the app may import it. ``tests/test_layers.py`` holds the line below.

App imports: none
"""
