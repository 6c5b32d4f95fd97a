"""
Talk to real nodes over DDS from the test.

The nodes themselves are started with :class:`bumper_mdp.app.processes.NodeProcess`
(through the ``nodes`` fixture): the installed executables found through the ament
index, each in its own process group, with the test's loopback-only environment.
"""

import time


def spin_until(node, predicate, timeout=10.0):
    """Spin ``node`` until ``predicate()`` is true; returns its last value."""
    import rclpy
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        rclpy.spin_once(node, timeout_sec=0.02)
    return predicate()


def spin_for(node, seconds):
    """Spin ``node`` for ``seconds``."""
    import rclpy
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)


def wait_subscribed(node, subscribers, timeout=30.0, publishers=()):
    """
    Spin until every topic of ``subscribers`` (topic -> node names) has them subscribed.

    A node that is still starting, or not yet discovered, misses what is published
    before; under load that is seconds. In the graph is not matched yet: each of
    ``publishers`` (this side's) must also count a subscription, and the other side
    gets a moment to match. Returns whether they all were in time.
    """
    def joined():
        return all(set(names) <= {i.node_name for i in node.get_subscriptions_info_by_topic(t)}
                   for t, names in subscribers.items()) and \
            all(p.get_subscription_count() >= 1 for p in publishers)
    ok = spin_until(node, joined, timeout)
    spin_for(node, 0.3)  # the other side of the match (a busy run lost a bump to it)
    return ok


def call(node, srv_type, name, request=None, timeout=10.0):
    """Call a service and return its response (assert it answers)."""
    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=timeout), f'{name} not available'
    future = client.call_async(request if request is not None else srv_type.Request())
    assert spin_until(node, future.done, timeout), f'{name} did not answer'
    node.destroy_client(client)
    return future.result()


def set_parameter(node, fqn, name, value, timeout=10.0):
    """Set one parameter of node ``fqn`` over its service; returns the SetParametersResult."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    return call(node, SetParameters, f'{fqn}/set_parameters', req, timeout).results[0]


def get_parameters(node, fqn, names, timeout=10.0):
    """Values of node ``fqn``'s parameters, as Python values."""
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python
    res = call(node, GetParameters, f'{fqn}/get_parameters',
               GetParameters.Request(names=list(names)), timeout)
    return [parameter_value_to_python(v) for v in res.values]
