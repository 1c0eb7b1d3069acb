# losae-fleet: the tablet's API over every robot's orchestrator (docs/fleet.md). One replica: one
# fleet search at a time; its own episodes in the claim's SQLite file (the robots' are theirs, in
# PostgreSQL). It presents the losae-fleet-token (its line of losae-api-tokens) to the
# orchestrators; add a robot to LOSAE_ROBOTS when you add its orchestrator.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: losae-fleet
  labels: {app.kubernetes.io/name: losae-fleet, app.kubernetes.io/part-of: losae}
spec:
  serviceName: losae-fleet
  replicas: 1
  selector:
    matchLabels: {app.kubernetes.io/name: losae-fleet}
  template:
    metadata:
      labels: {app.kubernetes.io/name: losae-fleet, app.kubernetes.io/part-of: losae}
      annotations: {prometheus.io/scrape: "true", prometheus.io/port: "9105"}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      terminationGracePeriodSeconds: 30
      containers:
        - name: fleet
          image: losae
          args: ["fleet"]
          ports:
            - {name: grpc, containerPort: 50055}
            - {name: metrics, containerPort: 9105}
          env:
            - {name: LOSAE_ROBOTS, value: "robot-1=losae-orchestrator-robot-1:50051,robot-2=losae-orchestrator-robot-2:50051"}
            - {name: LOSAE_REASONING_ADDR, value: "losae-reasoning:50053"}
            - {name: LOSAE_STORE, value: "sqlite:/var/lib/losae/fleet.db"}
            - {name: LOSAE_AUTH_TOKENS_FILE, value: /etc/losae/tokens/tokens}
            - {name: LOSAE_SERVICE_TOKEN_FILE, value: /etc/losae/fleet-token/token}
            - {name: LOSAE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_TLS_KEY, value: /etc/losae/tls/tls.key}
            - {name: LOSAE_TLS_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_SERVICE_TLS_CA, value: /etc/losae/tls/ca.crt}
            - {name: LOSAE_SERVICE_TLS_CERT, value: /etc/losae/tls/tls.crt}
            - {name: LOSAE_SERVICE_TLS_KEY, value: /etc/losae/tls/tls.key}
          resources:
            requests: {cpu: "100m", memory: 128Mi}
            limits: {memory: 512Mi}
          readinessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            periodSeconds: 10
          livenessProbe:
            exec: {command: ["/usr/local/bin/losae-entrypoint", "health"]}
            initialDelaySeconds: 10
            periodSeconds: 20
          securityContext: {allowPrivilegeEscalation: false}
          volumeMounts:
            - {name: data, mountPath: /var/lib/losae}
            - {name: tls, mountPath: /etc/losae/tls, readOnly: true}
            - {name: tokens, mountPath: /etc/losae/tokens, readOnly: true}
            - {name: fleet-token, mountPath: /etc/losae/fleet-token, readOnly: true}
      volumes:
        - name: tls
          secret: {secretName: losae-tls}
        - name: tokens
          secret: {secretName: losae-api-tokens}
        - name: fleet-token
          secret: {secretName: losae-fleet-token}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: {storage: 1Gi}
---
apiVersion: v1
kind: Service
metadata:
  name: losae-fleet
  labels: {app.kubernetes.io/name: losae-fleet, app.kubernetes.io/part-of: losae}
spec:
  selector: {app.kubernetes.io/name: losae-fleet}
  ports:
    - {name: grpc, port: 50055, targetPort: grpc}
    - {name: metrics, port: 9105, targetPort: metrics}
