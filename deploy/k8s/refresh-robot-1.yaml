# The robot's nightly refresh: at 02:00 it sweeps every waypoint no exploration swept in the last
# 20 hours, and each sweep's looks update its memory (what moved, what left, what came), so the
# morning's searches start from last night's farm rather than the first exploration's. Searches
# see only what they look at; on a farm where about two things change a day this is what keeps
# the memory right (README, the orchestrator's memory: `losae-eval --churn 0.1 --refresh-between`).
# While it runs the robot is busy: a FindObject then is refused as any second request is, so
# schedule it when no one searches.
# For robot 2 copy it with the orchestrator's file.
apiVersion: batch/v1
kind: CronJob
metadata:
  name: losae-refresh-robot-1
  labels: {app.kubernetes.io/name: losae-refresh, app.kubernetes.io/part-of: losae, losae.farm/robot: robot-1}
spec:
  schedule: "0 2 * * *"
  concurrencyPolicy: Forbid
  startingDeadlineSeconds: 3600
  jobTemplate:
    spec:
      backoffLimit: 2
      activeDeadlineSeconds: 10800
      template:
        metadata:
          labels: {app.kubernetes.io/name: losae-refresh, app.kubernetes.io/part-of: losae, losae.farm/robot: robot-1}
        spec:
          restartPolicy: Never
          securityContext: {runAsNonRoot: true, runAsUser: 10001}
          containers:
            - name: refresh
              image: losae
              args: ["losae", "explore", "--stale", "20h",
                     "--addr", "losae-orchestrator-robot-1:50051",
                     "--tls_ca", "/etc/losae/tls/ca.crt", "--tls_cert", "/etc/losae/tls/tls.crt",
                     "--tls_key", "/etc/losae/tls/tls.key", "--token_file", "/etc/losae/ops/token"]
              resources:
                requests: {cpu: "10m", memory: 32Mi}
                limits: {memory: 128Mi}
              securityContext: {allowPrivilegeEscalation: false}
              volumeMounts:
                - {name: tls, mountPath: /etc/losae/tls, readOnly: true}
                - {name: ops, mountPath: /etc/losae/ops, readOnly: true}
          volumes:
            - name: tls
              secret: {secretName: losae-tls}
            - name: ops
              secret: {secretName: losae-ops-token}
