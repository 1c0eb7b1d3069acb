# buf (https://buf.build) guards the project's own API, proto/losae/v1: `buf lint` for style,
# `buf breaking` for compatibility with the API as released (tag api-v1.0). tests/deploy/api_guard.sh
# runs both in tools/test.sh. proto/bosdyn is Boston Dynamics' API as published: it is built here
# but neither linted nor guarded (the guard runs with --path proto/losae/v1).
version: v2
modules:
  - path: proto
lint:
  use:
    - STANDARD
  except:
    # Kept deliberately, since renaming them would break every client in the field:
    # "SearchOrchestrator" and "SimControl" predate the Service suffix and are what apps call.
    - SERVICE_SUFFIX
    # FindObject and WatchEpisode both stream EpisodeEvent, and GetEpisode returns Episode: the
    # tablet renders one event type whichever call it came from, and one episode record.
    - RPC_REQUEST_RESPONSE_UNIQUE
    - RPC_RESPONSE_STANDARD_NAME
breaking:
  use:
    # Wire and source compatibility for the generated code an app already in the field was built
    # with: no field, message, service or package renamed, renumbered or removed.
    - FILE
