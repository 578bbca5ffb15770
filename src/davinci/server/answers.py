"""How the server's ROS services answer a request they cannot serve: ``success: false`` and why.

One rule for every service: a refusal (the request's fault) is answered with its message (and the
fields the refusal carries, e.g. a plan's reason); any other failure is logged and answered as an
internal error. The node never dies of a request.
"""

from __future__ import annotations

import functools
import traceback
from collections.abc import Callable
from typing import Any

import rospy


def answers_errors(
    response_type: type,
    refusal: type[Exception],
    fields: Callable[[Exception], dict[str, Any]] = lambda error: {},
) -> Callable:
    """Decorate a service handler: ``refusal`` -> ``success: false`` with its message and
    ``fields(error)``; anything else -> logged, ``internal error: ...``."""

    def wrap(handler: Callable) -> Callable:
        @functools.wraps(handler)
        def serve(self, request):
            try:
                return handler(self, request)
            except refusal as error:
                return response_type(success=False, message=str(error), **fields(error))
            except Exception as error:  # report, log, keep serving
                rospy.logerr(f"{handler.__name__} failed: {traceback.format_exc()}")
                return response_type(success=False, message=f"internal error: {error}")

        return serve

    return wrap
